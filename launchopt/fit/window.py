"""The part of a log that is fitted: at most ``max_span`` after the release, no denser than the shooting grid.

The estimation NLP (:mod:`launchopt.fit.problem`) has a shooting node at every
sample and at least one every ``node_spacing`` (1 s), and lifted residuals per
sample; its size, and with it the time and memory of a fit, grows with the time
span and with the number of samples. Two bounds keep it small whatever the log:

- **Span.** Only fixes up to ``max_span`` (:data:`MAX_FIT_SPAN`, 600 s) after the
  release are fitted, ten times the launches of the paper; later fixes are
  dropped with a note naming the file and the first dropped line. A log whose
  second fix is already beyond it (one huge gap) is refused, naming the line.
- **Decimation.** A log denser than the node spacing (its median step below
  3/4 of it) is thinned to the fix nearest each point of a grid at that
  spacing, with a note; a log about as dense (1 Hz with jitter, gaps) is kept
  whole. The node spacing is
  the fit's time scale: the NLP resolves the trajectory on that grid, which is
  fine for the balloon's responses (the drag time constants of slip and climb,
  a few seconds and longer; envelope cooling, minutes). Closer fixes would add
  little, as their (GPS) errors are correlated in time, while each enlarges the NLP.

With both, a fit has ``max_span / node_spacing + 1`` samples (601 by default) from
a regular log, and at most ``2 max_span / (0.75 node_spacing) + 1`` (1,601) from any
log (at least half the steps of a log kept whole are 0.75 s or longer), and at most
``max_span / node_spacing`` more shooting nodes than samples.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .logs import LogError

__all__ = ["MAX_FIT_SPAN", "DENSE_STEP", "span_count", "span_note", "limit_span", "decimate", "fit_window"]

MAX_FIT_SPAN = 600.0  #: Longest time after the release that is fitted by default. [s]
DENSE_STEP = 0.75  #: A log whose median step is below this share of the node spacing is decimated. [-]
_GAP_WORTH_NAMING = 60.0  # [s] a jump in time this long is called a gap in the notes


def _where(lines, index: int) -> tuple[str, int | None]:
    """'line N' of a sample (or 'sample N' without line numbers), and the line number."""
    if lines is None:
        return f"sample {index + 1}", None
    return f"line {int(lines[index])}", int(lines[index])


def span_count(time: np.ndarray, max_span: float) -> int:
    """How many of the samples (times since the release, increasing) lie within ``max_span``."""
    return int(np.searchsorted(time, max_span * (1.0 + 1e-12), side="right"))


def span_note(time: np.ndarray, lines, source: str | None, max_span: float) -> str | None:
    """The note on fixes beyond ``max_span`` after the release (None: there are none).

    Parameters
    ----------
    time : numpy.ndarray
        Times since the release, increasing. [s]
    lines : numpy.ndarray or None
        Line number of each sample.
    source : str or None
        The log file.
    max_span : float
        Longest time after the release that is fitted. [s]

    Raises
    ------
    LogError
        Fewer than two samples within the span (e.g. one huge gap after the
        first fix), naming the file and the line of the next fix.
    """
    if not (math.isfinite(max_span) and max_span > 0.0):
        raise ValueError(f"max_span: expected a time > 0 s, got {max_span!r}")
    kept = span_count(time, max_span)
    if kept == time.size:
        return None
    where, line = _where(lines, kept)
    when = f"{time[kept]:.6g} s after the release"
    if kept and time[kept] - time[kept - 1] > _GAP_WORTH_NAMING:
        when += f", after a gap of {time[kept] - time[kept - 1]:.6g} s from {_where(lines, kept - 1)[0]}"
    if kept < 2:
        raise LogError(f"expected at least 2 fixes within the {max_span:g} s after the release that a fit covers, got {kept}: "
                       f"the next fix, {where}, is {when}; choose the release time (and end time) of the window to fit", source, line, "time")
    return (f"{source or 'the log'}: fitted the first {max_span:g} s after the release, the span a fit covers (FitSettings.max_span; "
            f"the NLP grows with the span): dropped the {time.size - kept} fix(es) from {where} on ({when}); "
            "choose another window with the release and end times")


def limit_span(measurements, max_span: float = MAX_FIT_SPAN):
    """The measurements up to ``max_span`` after the release; later ones dropped with a note (see :func:`span_note`)."""
    note = span_note(measurements.time, measurements.line_numbers, measurements.source, max_span)
    if note is None:
        return measurements
    kept = span_count(measurements.time, max_span)
    return _subset(measurements, np.arange(kept), note, float(measurements.time[kept - 1]))


def decimate(measurements, spacing: float):
    """A log denser than ``spacing`` thinned to the sample nearest each point of a grid at that spacing, with a note.

    Dense: the median step is below :data:`DENSE_STEP` times ``spacing``; other
    logs are returned as they are.

    Parameters
    ----------
    measurements : Measurements
    spacing : float
        The fit's time scale, its shooting-node spacing. [s]
    """
    if not (math.isfinite(spacing) and spacing > 0.0):
        raise ValueError(f"spacing: expected a time > 0 s, got {spacing!r}")
    time = measurements.time
    if np.median(np.diff(time)) >= DENSE_STEP * spacing:
        return measurements
    offset = (time - time[0]) / spacing
    grid = np.floor(offset + 0.5)
    order = np.lexsort((np.abs(offset - grid), grid))  # by grid point, the nearest sample first
    _, first = np.unique(grid[order], return_index=True)
    keep = np.sort(order[first])
    if keep.size == time.size:
        return measurements
    rate = (time.size - 1) / (time[-1] - time[0])
    note = (f"{measurements.source or 'the log'}: decimated {time.size} fixes ({rate:.3g} per second) to {keep.size}, the one nearest each "
            f"{spacing:g} s: that is the fit's time scale, its shooting-node spacing (ShootingSettings.node_spacing), on which the NLP "
            "resolves the trajectory (the balloon responds over seconds to minutes); closer fixes add little about the trajectory "
            "(their errors are correlated in time), but each enlarges the NLP")
    return _subset(measurements, keep, note, float(time[-1]))


def fit_window(measurements, max_span: float = MAX_FIT_SPAN, spacing: float = 1.0):
    """:func:`limit_span` then :func:`decimate`: the measurements a fit uses (bounded in size)."""
    return decimate(limit_span(measurements, max_span), spacing)


def _subset(measurements, index: np.ndarray, note: str, until: float):
    """The samples at ``index`` (burner record cut at ``until``), with a note added."""
    pick = lambda value: None if value is None else value[index]  # noqa: E731
    burner_times, burner_values = measurements.burner_times, measurements.burner_values
    if burner_times is not None:
        last = max(1, int(np.searchsorted(burner_times, until, side="right")))
        burner_times, burner_values = burner_times[:last], burner_values[:last]
    return dataclasses.replace(
        measurements, time=measurements.time[index], distance=pick(measurements.distance), height=pick(measurements.height),
        envelope_temperature=pick(measurements.envelope_temperature), line_numbers=pick(measurements.line_numbers),
        burner_times=burner_times, burner_values=burner_values, notes=measurements.notes + (note,),
    )
