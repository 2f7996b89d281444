"""The figures of sampled flights, on arrays of many flights at once (a launch is a batch of one).

:func:`flight_summary` is what :meth:`launchopt.Trajectory.summary` and
:func:`launchopt.simulate_many` both report from the samples: the highest
point (the vertex of the parabola through the highest sample and its
neighbours), the deepest point below the ground, the hottest envelope and
the final state. Its keys are the flat names of ``results.csv``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["quadratic_peaks", "flight_summary", "SUMMARY_FIELDS"]

#: The keys of :func:`flight_summary`, in order.
SUMMARY_FIELDS = (
    "max_height_m", "time_of_max_height_s", "distance_at_max_height_m", "max_ground_penetration_m", "fuel_kg",
    "max_envelope_temperature_K", "never_exceed_exceeded", "final_time_s", "final_distance_m", "final_height_m",
    "final_slip_speed_m_s", "final_vertical_speed_m_s", "final_envelope_temperature_K", "final_fuel_kg",
)


def quadratic_peaks(times: np.ndarray, y: np.ndarray, last: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertex of the parabola through the highest sample of each row and its neighbours: (time, value).

    ``times`` and ``y`` are (rows, samples), samples after ``last[row]``
    -inf in ``y``; at an end of a row, or where the parabola opens upwards,
    the highest sample itself.
    """
    return _vertex(times, y, np.argmax(y, axis=1), last)


def _vertex(times: np.ndarray, y: np.ndarray, k: np.ndarray, last: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    point = np.arange(y.shape[0])
    inner = (k > 0) & (k < last)
    km, kp = np.clip(k - 1, 0, None), np.minimum(k + 1, last)
    t0, t1, t2 = times[point, km], times[point, k], times[point, kp]
    y0, y1, y2 = y[point, km], y[point, k], y[point, kp]
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = np.where(inner, (t0 - t1) * (t0 - t2) * (t1 - t2), 1.0)
        a = (t2 * (y1 - y0) + t1 * (y0 - y2) + t0 * (y2 - y1)) / denom
        b = (t2**2 * (y0 - y1) + t1**2 * (y2 - y0) + t0**2 * (y1 - y2)) / denom
        vertex = inner & (a < 0.0)
        tv = np.where(vertex, -b / (2.0 * np.where(vertex, a, 1.0)), t1)
        c = y1 - a * t1**2 - b * t1
        yv = np.where(vertex, a * tv**2 + b * tv + c, y1)
    return tv, yv


def _at_peak(times: np.ndarray, values: np.ndarray, t_peak: np.ndarray, k: np.ndarray, last: np.ndarray) -> np.ndarray:
    """Each row's ``values`` at its peak time, linear between samples (``numpy.interp``'s arithmetic).

    The vertex of the parabola through samples k - 1, k, k + 1 lies between
    them, so its interval is the one just before or just after sample k.
    """
    point = np.arange(values.shape[0])
    j = np.clip(np.where(t_peak < times[point, k], k - 1, k), 0, last)
    after = np.minimum(j + 1, last)
    t_a, t_b, v_a, v_b = times[point, j], times[point, after], values[point, j], values[point, after]
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = (v_b - v_a) / (t_b - t_a)
    return np.where((t_peak == t_a) | (t_b <= t_a), v_a, slope * (t_peak - t_a) + v_a)


def flight_summary(times: np.ndarray, states: np.ndarray, names: tuple[str, ...], limits: np.ndarray,
                   last: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """The summary figures of many sampled flights, one entry per flight.

    Parameters
    ----------
    times : numpy.ndarray
        Sample times, (flights, samples), or (samples,) shared by all. [s]
    states : numpy.ndarray
        (flights, n_states, samples): each state's samples of a flight one row. [SI]
    names : tuple of str
        State names (``x``, ``u``, ``z``, ``vz``, ``Tg``, ``fuel_mass`` are read).
    limits : numpy.ndarray
        Never-exceed envelope temperature of each flight. [K]
    last : numpy.ndarray, optional
        Index of each flight's last sample (a flight that stopped early);
        later samples are ignored. Default: every sample.

    Returns
    -------
    dict of str to numpy.ndarray
        :data:`SUMMARY_FIELDS`: highest point [m], its time [s] and distance
        [m] (linear between samples), deepest point below the ground [m],
        fuel [kg], hottest envelope [K] and whether it exceeded the limit, and
        the final time, distance, height, slip and vertical speeds, envelope
        temperature and fuel.
    """
    ix, iu, iz, ivz, itg, ifuel = (names.index(n) for n in ("x", "u", "z", "vz", "Tg", "fuel_mass"))
    count, _, samples = states.shape
    last = np.full(count, samples - 1) if last is None else np.asarray(last)
    times = np.broadcast_to(times, (count, samples))
    point = np.arange(count)
    z, tg = states[:, iz], states[:, itg]
    peak = np.argmax(z, axis=1)
    if np.any(last < samples - 1):  # each flight's samples up to its last only, read in place (no masked copies)
        valid = np.arange(samples)[None, :] <= last[:, None]
        late = np.nonzero(peak > last)[0]  # a higher sample after the last: the highest of those up to it
        if late.size:
            peak[late] = np.argmax(np.where(valid[late], z[late], -np.inf), axis=1)
        z_low = np.min(z, axis=1, where=valid, initial=np.inf)
        tg_max = np.max(tg, axis=1, where=valid, initial=-np.inf)
    else:
        z_low, tg_max = np.min(z, axis=1), np.max(tg, axis=1)
    # the first highest sample of all is the first of those up to the last where it is among them
    t_peak, z_peak = _vertex(times, z, peak, last)  # reads samples peak - 1 .. min(peak + 1, last) only
    final = states[point, :, last].T
    return {
        "max_height_m": z_peak, "time_of_max_height_s": t_peak,
        "distance_at_max_height_m": _at_peak(times, states[:, ix], t_peak, peak, last),
        "max_ground_penetration_m": np.maximum(0.0, -z_low),
        "fuel_kg": final[ifuel], "max_envelope_temperature_K": tg_max, "never_exceed_exceeded": tg_max > limits,
        "final_time_s": times[point, last], "final_distance_m": final[ix], "final_height_m": final[iz],
        "final_slip_speed_m_s": final[iu], "final_vertical_speed_m_s": final[ivz],
        "final_envelope_temperature_K": final[itg], "final_fuel_kg": final[ifuel],
    }
