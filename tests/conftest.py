import os
from pathlib import Path

import pytest
from hypothesis import settings

os.environ.setdefault("MPLBACKEND", "Agg")

# The property tests draw the same examples at every run (a seed derived from each test), so that a
# run of the suite passes or fails the same way; HYPOTHESIS_PROFILE=explore draws new ones, and more
# (how the knife edge of test_shooting's random scenarios was found).
settings.register_profile("repeatable", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False, max_examples=60)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "repeatable"))

ROOT = Path(__file__).resolve().parents[1]
CASE_U = ROOT / "problems" / "daidzic_case_u.yaml"


@pytest.fixture(scope="session")
def case_u_path() -> Path:
    return CASE_U


@pytest.fixture(scope="session")
def case_u():
    import launchopt

    return launchopt.load_scenario(CASE_U)


@pytest.fixture(scope="module")
def burning(case_u):
    """Case U with an open envelope and twin 3-MW burners at 80 %, released at 110 degC, 45 s (the burner-schedule tests)."""
    from dataclasses import replace

    from launchopt.params import Burners, Thermal, ThermalModel

    return replace(
        case_u,
        thermal=Thermal(model=ThermalModel.OPEN_ENVELOPE, heat_loss_coefficient=3.0),
        burners=Burners(count=2, power=3.0e6, efficiency=0.8),
        launch=replace(case_u.launch, envelope_temperature=383.15),
        simulation=replace(case_u.simulation, duration=45.0),
    )
