import os
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = Path(__file__).resolve().parents[1]
CASE_U = ROOT / "problems" / "daidzic_case_u.yaml"


@pytest.fixture(scope="session")
def case_u_path() -> Path:
    return CASE_U


@pytest.fixture(scope="session")
def case_u():
    import launchopt

    return launchopt.load_scenario(CASE_U)
