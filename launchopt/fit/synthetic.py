"""Synthetic flight logs: a simulated launch plus GPS-like noise (for tests and examples).

GNSS position errors of a consumer logger are not white: most of the error
drifts slowly (satellite geometry, atmosphere, multipath), with a small
white jitter on top. Each axis here gets a first-order Gauss-Markov process
(standard deviation ``drift``, correlation time ``correlation_time``) plus
white noise, and the values are rounded as a logger writes them.

Regenerate the example in ``problems/`` with::

    python -m launchopt.fit.synthetic
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..output import atomic_write_text
from ..params import Burn, Method, Scenario
from ..scenario import load_scenario
from ..simulate import simulate
from .geo import lat_lon_from_east_north

__all__ = ["GpsNoise", "gauss_markov", "sample_launch", "write_synthetic_log", "EXAMPLE_TRUTH"]


@dataclass(frozen=True)
class GpsNoise:
    """Error model of a logged fix (defaults: a consumer GNSS logger in open sky)."""

    horizontal_white: float = 0.4  #: White jitter per horizontal axis. [m]
    horizontal_drift: float = 1.2  #: Gauss-Markov drift per horizontal axis. [m]
    vertical_white: float = 0.8  #: [m]
    vertical_drift: float = 2.5  #: [m]
    correlation_time: float = 40.0  #: Of the drift. [s]
    temperature_white: float = 1.0  #: Envelope thermistor noise. [K]


def gauss_markov(times: np.ndarray, sigma: float, correlation_time: float, rng: np.random.Generator) -> np.ndarray:
    """Stationary first-order Gauss-Markov samples (exact discretisation on irregular times). [same unit as sigma]"""
    out = np.empty(len(times))
    out[0] = sigma * rng.standard_normal()
    for k in range(1, len(times)):
        phi = math.exp(-(times[k] - times[k - 1]) / correlation_time)
        out[k] = phi * out[k - 1] + sigma * math.sqrt(1.0 - phi * phi) * rng.standard_normal()
    return out


def sample_launch(scenario: Scenario, times: np.ndarray, step: float = 0.05) -> dict[str, np.ndarray]:
    """True x, z, Tg and burner fraction of a simulated launch (cvodes) at the given times since release. [SI]"""
    duration = float(times[-1])
    settings = dataclasses.replace(scenario.simulation, duration=duration, step=min(step, duration), method=Method.CVODES)
    trajectory = simulate(dataclasses.replace(scenario, simulation=settings))
    steps = np.diff(np.append(times, times[-1] + (times[-1] - times[-2])))
    return {
        "x": np.interp(times, trajectory.t, trajectory.x),
        "z": np.interp(times, trajectory.t, trajectory.z),
        "Tg": np.interp(times, trajectory.t, trajectory.Tg),
        "burner_fraction": np.array([scenario.burners.fraction(t, t + h) for t, h in zip(times, steps)]),
    }


def write_synthetic_log(
    path: str | Path,
    truth: Scenario,
    duration: float = 60.0,
    rate: float = 1.0,
    seed: int = 0,
    noise: GpsNoise = GpsNoise(),
    pre_release: float = 0.0,
    origin: tuple[float, float] = (46.95, 7.45),
    bearing: float = 70.0,
    elevation: float = 540.0,
    temperature: bool = False,
    header: str = "",
) -> Path:
    """Write a CSV log (time_s, lat_deg, lon_deg, altitude_m above sea level, ...) of a simulated launch.

    Parameters
    ----------
    path : str or Path
    truth : Scenario
        The launch to simulate, with the true coefficients.
    duration, rate : float
        Length after release [s] and fix rate [1/s].
    seed : int
        Of the noise.
    noise : GpsNoise
    pre_release : float
        Fixes before the release (held on the ground). [s]
    origin, bearing, elevation
        Release point (lat, lon) [deg], direction of travel from north [deg]
        and altitude of the launch field above sea level [m].
    temperature : bool
        Also write envelope_temperature_K and burner_fraction columns.
    header : str
        Comment lines (without the leading '#') put at the top.
    """
    rng = np.random.default_rng(seed)
    n_before = int(round(pre_release * rate))
    log_time = np.arange(-n_before, int(round(duration * rate)) + 1) / rate
    after = log_time >= 0.0
    true = sample_launch(truth, log_time[after])
    x, z = np.zeros(log_time.size), np.zeros(log_time.size)
    x[after], z[after] = true["x"], true["z"]
    t_shift = log_time - log_time[0]
    axis = np.radians(bearing)
    east = x * math.sin(axis) + gauss_markov(t_shift, noise.horizontal_drift, noise.correlation_time, rng) + noise.horizontal_white * rng.standard_normal(x.size)
    north = x * math.cos(axis) + gauss_markov(t_shift, noise.horizontal_drift, noise.correlation_time, rng) + noise.horizontal_white * rng.standard_normal(x.size)
    altitude = elevation + z + gauss_markov(t_shift, noise.vertical_drift, noise.correlation_time, rng) + noise.vertical_white * rng.standard_normal(x.size)
    lat, lon = lat_lon_from_east_north(east, north, *origin)
    columns = ["time_s", "lat_deg", "lon_deg", "altitude_m"] + (["envelope_temperature_K", "burner_fraction"] if temperature else [])
    lines = [f"# {line}".rstrip() for line in header.strip("\n").splitlines()] + [",".join(columns)]
    tg = np.full(log_time.size, truth.launch.envelope_temperature)
    q = np.zeros(log_time.size)
    tg[after], q[after] = true["Tg"], true["burner_fraction"]
    tg = tg + noise.temperature_white * rng.standard_normal(tg.size)
    for k, t in enumerate(t_shift):
        row = [f"{t:.1f}", f"{lat[k]:.7f}", f"{lon[k]:.7f}", f"{altitude[k]:.1f}"]
        if temperature:
            row += [f"{tg[k]:.1f}", f"{q[k]:.3f}"]
        lines.append(",".join(row))
    return atomic_write_text(path, "\n".join(lines) + "\n")


#: True values of the example log problems/fit_windy_launch.csv (the YAML holds the prior guesses).
EXAMPLE_TRUTH = {
    "lift_coefficient": 0.32,
    "drag_coefficient_lateral": 0.85,
    "drag_coefficient_vertical": 0.5,
    "heat_loss_coefficient": 4.5,
}
EXAMPLE_BURNS = (Burn(start=0.0, end=4.0, burners=2), Burn(start=14.0, end=18.0, burners=1), Burn(start=30.0, end=33.0, burners=2))
EXAMPLE_SEED = 2024


def _example_header(truth: Scenario) -> str:
    burns = ", ".join(f"{b.burners} burner(s) {b.start:g}-{b.end:g} s" for b in EXAMPLE_BURNS)
    values = ", ".join(f"{k} = {v:g}" for k, v in EXAMPLE_TRUTH.items())
    return f"""\
SYNTHETIC LOG - made by simulation plus realistic GPS noise, not a real flight.
Made by: python -m launchopt.fit.synthetic  (launchopt/fit/synthetic.py, seed {EXAMPLE_SEED})
Truth: problems/fit_windy_launch.yaml with {values};
       burns after release: {burns} (the burner_fraction column).
Simulated with launchopt.simulate (cvodes), sampled at 1 Hz; the logger starts 5 s before the release.
Noise: per horizontal axis 1.2 m Gauss-Markov drift (40 s correlation time) + 0.4 m white;
       vertical 2.5 m drift + 0.8 m white; envelope thermistor 1.0 K white; rounded to 1e-7 deg, 0.1 m, 0.1 K.
Columns: time_s since the logger started; WGS-84 lat/lon; altitude_m above sea level (field at 540 m);
         envelope_temperature_K; burner_fraction of the installed power from this fix to the next.
Fit:  launchopt fit problems/fit_windy_launch.csv --scenario problems/fit_windy_launch.yaml --out out/fit \\
          --release-time 5 --launch-elevation 540 \\
          --free lift_coefficient,drag_coefficient_lateral,drag_coefficient_vertical,heat_loss_coefficient
The positions get the gauss_markov error model by default (GPS); with --errors white the intervals
are several times too narrow for this drifting noise (see tests/test_fit_estimate.py)."""


def _write_example(problems: Path) -> Path:
    prior = load_scenario(problems / "fit_windy_launch.yaml")
    values = {("balloon" if k != "heat_loss_coefficient" else "thermal", k): v for k, v in EXAMPLE_TRUTH.items()}
    balloon = dataclasses.replace(prior.balloon, **{k: v for (s, k), v in values.items() if s == "balloon"})
    thermal = dataclasses.replace(prior.thermal, heat_loss_coefficient=EXAMPLE_TRUTH["heat_loss_coefficient"])
    truth = dataclasses.replace(prior, balloon=balloon, thermal=thermal, burners=dataclasses.replace(prior.burners, schedule=EXAMPLE_BURNS))
    return write_synthetic_log(problems / "fit_windy_launch.csv", truth, duration=60.0, seed=EXAMPLE_SEED, pre_release=5.0,
                               temperature=True, header=_example_header(truth))


if __name__ == "__main__":  # pragma: no cover - regenerates the example
    print(_write_example(Path(__file__).resolve().parents[2] / "problems"))
