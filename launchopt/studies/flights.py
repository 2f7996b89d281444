"""Many flights of one model at once, and their clearance: the function the shooting solver finds the root of.

:func:`fly` integrates a batch of launches (a release state and a parameter
vector each) on the packed fixed-step grid of :mod:`launchopt.integrate`
(RK4, compiled when asked), in chunks of :data:`CHUNK_STEPS` steps: a flight
of ``horizon: auto`` ends where it has passed the last obstacle plus the tail
(the rule of :func:`launchopt.integrate.passing_end`, vectorised), and only
the flights that have not passed it yet go on to the next chunk.

:func:`clearance_margins` is the worst margin of each flight over the ground
and its obstacles, in metres, negative when a requirement is violated:

- the ground: the lowest height after release while coming down (or below
  the ground), refined by a parabola through the three samples around it;
  +inf for a flight that never comes down;
- each obstacle (any type of the protocol, from its profile: the distances at
  which the requirement changes and the heights there, linear in between):
  at every crossing of an edge, the height there less the requirement, both
  x(t) and z(t) interpolated by the cubic through the four samples around the
  crossing (error O(h^4)); inside the span, the least height above the
  requirement, refined by a parabola. An obstacle the flight never reaches
  is -inf.

It is continuous in the release temperature wherever the flights are, which
is what the bracketing of :mod:`launchopt.studies.bracket` needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..integrate import PACK, integrate_packs, mapped_grid
from ..integrate.packed import compiled_mapped_grid
from ..params import Method

__all__ = ["CHUNK_STEPS", "Grid", "Flights", "fly", "clearance_margins"]

#: Steps of one batch call; a longer flight takes several (only the flights still short of their end). One grid
#: length for every horizon: the compiled grid is built once per model (a grid of a 600-s horizon in one call
#: took 20 s to compile, and its output buffer ~7 ms a call to set up). 200 steps (20 s at 0.1 s) bracketed
#: issue 17's 200-point envelope (flights of 18-33 s) in 0.107 s against 0.174 s with 400 steps and 0.126 s
#: with 100 (medians of 5, same answers bit for bit): a flight ends at most a chunk after its end.
CHUNK_STEPS = 200
_NEWTON_ITERATIONS = 6


@dataclass(frozen=True)
class Grid:
    """How a group of flights is integrated.

    Attributes
    ----------
    options : ModelOptions
        The model (no ground: the optimisation's ODE).
    step : float
        RK4 step. [s]
    steps : int
        Steps of the longest flight (the fixed horizon, or with ``auto`` the longest allowed).
    auto : bool
        Each flight ends ``tail`` after passing ``end_distance``.
    end_distance, tail : float
        [m], [s]
    jit : bool
        Compile the grid to C.
    threads : int
        Threads of the mapped grid.
    zeros : tuple of int
        Parameters 0 at every launch (folded into the compiled step).
    packs : int
        Packs of :data:`~launchopt.integrate.PACK` launches in one mapped call: every call of the
        group uses this one map (more launches take several calls, fewer are padded), since
        building a map for each new count took ~30 ms.
    """

    options: object
    step: float
    steps: int
    auto: bool
    end_distance: float = math.nan
    tail: float = 0.0
    jit: bool = False
    threads: int = 1
    zeros: tuple[int, ...] = ()
    packs: int = 1


@dataclass(frozen=True)
class Flights:
    """Sampled flights: ``states`` (flights, n_states, samples) at times ``step * k``; each flight's last sample ``end``."""

    states: np.ndarray
    step: float
    end: np.ndarray  #: index of each flight's last sample (with ``horizon: auto``, the first at or after its end time)
    passed: np.ndarray  #: the flight passed the end distance (always True without one)
    #: Each flight's end [s]: with ``horizon: auto`` the crossing of the end distance (the cubic through the four
    #: samples around it) plus the tail, between samples; None: the time of its last sample.
    end_time: np.ndarray | None = None

    def state(self, index: int) -> np.ndarray:
        return self.states[:, index, :]

    def last(self, index: int) -> np.ndarray:
        """The state ``index`` at each flight's last sample."""
        return self.states[np.arange(self.end.size), index, self.end]


def fly(grid: Grid, x0: np.ndarray, p: np.ndarray, ix: int, n_controls: int) -> Flights:
    """Integrate launches (a row of ``x0`` and ``p`` each) until each one's end; see the module notes."""
    count, n_states = x0.shape
    chunk = min(CHUNK_STEPS, grid.steps)
    controls = np.zeros((n_controls, chunk))
    pieces: list[np.ndarray] = []  # the first with the release states, every launch's; the others NaN but for those flown
    current, active = x0.copy(), np.ones(count, bool)
    end, passed = np.full(count, grid.steps), np.zeros(count, bool)
    done = 0
    while active.any() and done < grid.steps:
        rows = np.nonzero(active)[0]
        packs = _packs_for(rows.size, grid.packs)
        mapped = _mapped(grid, chunk, packs)
        parts = [integrate_packs(mapped, packs, current[part], controls, p[part], grid.step, PACK)
                 for part in np.array_split(rows, -(-rows.size // (packs * PACK)))]
        states = parts[0] if len(parts) == 1 else np.concatenate(parts)
        if not pieces:  # every launch flies the first chunk: its samples as they come (no copy)
            pieces.append(states)
        else:
            piece = np.full((count, n_states, chunk), np.nan)
            piece[rows] = states[:, :, 1:]
            pieces.append(piece)
        current[rows] = states[:, :, -1]
        done += chunk
        if grid.auto:
            x = np.concatenate([piece[rows, ix, :] for piece in pieces], axis=1) if len(pieces) > 1 else states[:, ix, :]
            found, at = _passing_ends(x, grid.step, grid.end_distance, grid.tail)
            end[rows[found]], passed[rows[found]] = at[found], True
            active[rows[found]] = False
    states = (pieces[0] if len(pieces) == 1 else np.concatenate(pieces, axis=2))[:, :, : grid.steps + 1]
    end = np.minimum(end, grid.steps)
    if not grid.auto:
        passed = ~np.isfinite(grid.end_distance) | (np.nanmax(states[:, ix, :], axis=1) > grid.end_distance)
        return Flights(states, grid.step, end, passed)
    end_time = grid.step * end.astype(float)
    end_time[passed] = end_times(states[:, ix, :][passed], grid.step, grid.end_distance, grid.tail)  # x alone
    return Flights(states, grid.step, end, passed, np.minimum(end_time, grid.step * end))


def end_times(x: np.ndarray, step: float, distance, tail) -> np.ndarray:
    """Each flight's end with ``horizon: auto``: when ``x`` (flights x samples, every ``step``) first crosses ``distance``
    (the cubic through the four samples around the crossing, as an obstacle's edge), plus ``tail``. [s]

    ``distance`` and ``tail``: one for all flights, or one each. A flight that never reaches it: inf.
    """
    count = x.shape[0]
    distance = np.broadcast_to(np.asarray(distance, dtype=float), (count,))
    beyond = x >= distance[:, None]
    k = np.argmax(beyond, axis=1)  # the first sample at or beyond: the crossing is before it
    rows = np.arange(count)
    crossed = np.where(beyond.any(axis=1), 0.0, math.inf)
    moving = k > 0  # k == 0: released at or beyond it (or never there)
    if moving.any():
        crossed[moving] = _crossing(x, rows[moving], k[moving] - 1, distance, _last_samples(x))
    return step * crossed + np.broadcast_to(np.asarray(tail, dtype=float), (count,))


def _mapped(grid: Grid, chunk: int, packs: int):
    """The grid of ``chunk`` steps over ``packs`` packs: compiled with its map when ``grid.jit``, in one thread.

    A map over threads is a CasADi Map to build in every process, ~0.5 us an output (a 2-thread map of 64
    packs: ~37 ms), which the flights of a few hundred points do not earn back: issue 17's envelope took
    0.58-0.64 s in one thread against 0.62-0.66 s in two (200 points), 1.65-1.83 s against 1.70-1.85 s
    (1,000 points; whole commands in alternation, medians of 5).
    """
    if not grid.jit:
        return mapped_grid(grid.options, Method.RK4, chunk, packs, False, min(grid.threads, packs), grid.zeros, PACK)
    return compiled_mapped_grid(grid.options, Method.RK4, chunk, packs, grid.zeros, PACK)


def _packs_for(launches: int, most: int) -> int:
    """Packs of the map that flies ``launches`` (the group's ``most`` packs for a full batch): the least power of two
    that holds them, at most ``most``. A map per count costs its build (~ms, once per process); padding a
    few flights, still flying (the calm ones of an envelope fly the whole 600 s) to a full batch's packs
    cost a full batch's arithmetic at every chunk."""
    need = -(-launches // PACK)
    return min(most, 1 << max(0, need - 1).bit_length())


def _passing_ends(x: np.ndarray, step: float, distance: float, tail: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`launchopt.integrate.passing_end` of each flight of ``x`` (flights x samples so far): passed, and the end index."""
    samples = x.shape[1]
    beyond = x > distance
    has = beyond.any(axis=1)
    first_beyond = np.argmax(beyond, axis=1)
    k = np.argmax(x >= distance, axis=1)
    before = np.maximum(k - 1, 0)
    taken = np.arange(x.shape[0])
    x0, x1 = x[taken, before], x[taken, k]
    with np.errstate(divide="ignore", invalid="ignore"):
        crossed = np.where(k == 0, 0.0, step * (before + (distance - x0) / (x1 - x0)))
    after = np.ceil((crossed + tail - 1e-9) / step - 1e-9).astype(int)  # the first sample at or after the end time
    at = np.maximum(after, first_beyond)
    return has & (after < samples), at


def clearance_margins(flights: Flights, ix: int, iz: int, ivz: int, profiles: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """Worst margin of each flight over the ground and its obstacles (see the module notes). [m]

    ``profiles``: one (distances, required heights) pair per obstacle, each
    (flights x edges), the margin included in the heights.
    """
    x, z, vz = flights.state(ix), flights.state(iz), flights.state(ivz)
    samples = x.shape[1]
    index = np.arange(samples)[None, :]
    valid = index <= flights.end[:, None]
    end_time = flights.step * flights.end if flights.end_time is None else flights.end_time
    ends = end_time / flights.step  # in samples
    after_release = (index <= ends[:, None] + 1e-9) & valid
    after_release[:, 0] = False
    # The ground: the lowest point while descending (or below the ground), not the first samples of a
    # climb from the ground, whose few millimetres say nothing about coming back down (and would
    # flatten the margin of every flight that clears); +inf for a flight that never descends. Up to
    # the flight's end exactly: a flight still coming down there has its height at that instant,
    # not at the sample after it (whose height, with the step, would move the answer by the step).
    coming_down = after_release & ((vz < 0.0) | (z < 0.0))
    margin = _least(z, coming_down, after_release)
    rows, last = np.arange(x.shape[0]), _last_samples(x)
    z_end, vz_end = _at(z, rows, ends, last), _at(vz, rows, ends, last)
    margin = np.where((ends > 0.0) & ((vz_end < 0.0) | (z_end < 0.0)), np.minimum(margin, z_end), margin)
    for distances, heights in profiles:
        margin = np.minimum(margin, _obstacle_margin(x, z, valid, distances, heights, last))
    return margin


def _least(y: np.ndarray, among: np.ndarray, around: np.ndarray) -> np.ndarray:
    """Least of each row of ``y`` over ``among`` (inf if none), refined by the parabola through its neighbours in ``around``."""
    rows = np.arange(y.shape[0])
    k = np.argmin(np.where(among, y, np.inf), axis=1)
    least = np.where(among[rows, k], y[rows, k], np.inf)
    lo, hi = np.maximum(k - 1, 0), np.minimum(k + 1, y.shape[1] - 1)
    interior = (k > 0) & (k < y.shape[1] - 1) & around[rows, lo] & around[rows, hi] & np.isfinite(least)
    before, after = y[rows, lo], y[rows, hi]
    with np.errstate(invalid="ignore", divide="ignore"):
        curvature = after - 2.0 * least + before
        refined = least - (after - before) ** 2 / (8.0 * curvature)
    return np.where(interior & (curvature > 0.0) & np.isfinite(refined), refined, least)


def _obstacle_margin(x, z, valid, distances: np.ndarray, heights: np.ndarray, last: np.ndarray) -> np.ndarray:
    """Least z - requirement over one obstacle of each flight; -inf where never reached."""
    count = x.shape[0]
    best = np.full(count, np.inf)
    for s in range(distances.shape[1] - 1):  # inside each stretch between two edges
        x0, x1 = distances[:, s : s + 1], distances[:, s + 1 : s + 2]
        if not np.any(x1 > x0):
            continue  # no width (a line): its edges' crossings below say it all
        h0, h1 = heights[:, s : s + 1], heights[:, s + 1 : s + 2]
        inside = valid & (x >= x0) & (x <= x1)
        with np.errstate(invalid="ignore", divide="ignore"):  # a flight's stretch of no width: no sample inside
            required = h0 + (h1 - h0) * (x - x0) / (x1 - x0)
        best = np.minimum(best, _least(z - required, inside, inside))
    for e in range(distances.shape[1]):  # at every crossing of every edge
        rows, at = _edge_crossings(x, z, valid, distances[:, e], last)
        np.minimum.at(best, rows, at - heights[rows, e])
    return np.where(np.isfinite(best), best, -np.inf)


def _edge_crossings(x, z, valid, edge: np.ndarray, last: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every crossing of ``edge`` (one per flight): the flight's row and its height there (cubic interpolation)."""
    side = x - edge[:, None]
    rows, k = np.nonzero((side[:, :-1] * side[:, 1:] < 0.0) & valid[:, 1:])
    if rows.size == 0:
        return rows, np.zeros(0)
    return rows, _at(z, rows, _crossing(x, rows, k, edge, last), last)


def _last_samples(x: np.ndarray) -> np.ndarray:
    """Each flight's last integrated (finite) sample."""
    return x.shape[1] - 1 - np.argmax(np.isfinite(x)[:, ::-1], axis=1)


def _window(y: np.ndarray, rows: np.ndarray, s: np.ndarray, last: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The four samples of each row of ``y`` around the position ``s`` (in samples), within its integrated ones
    (up to ``last``, each flight's), and their first index."""
    base = np.maximum(0, np.minimum(np.floor(s).astype(int) - 1, last[rows] - 3))
    return y[rows[:, None], base[:, None] + np.arange(4)[None, :]], base


def _at(y: np.ndarray, rows: np.ndarray, s: np.ndarray, last: np.ndarray) -> np.ndarray:
    """``y`` of the flights ``rows`` at the positions ``s`` (in samples, between them): the cubic through the four around."""
    nodes, base = _window(y, rows, s, last)
    return _cubic(nodes, s - base)[0]


def _crossing(x: np.ndarray, rows: np.ndarray, k: np.ndarray, edge: np.ndarray, last: np.ndarray) -> np.ndarray:
    """Where ``x`` of the flights ``rows`` crosses their ``edge`` between samples k and k + 1 (in samples): the
    linear crossing, then Newton on the cubic through the four samples around, kept within the step."""
    level = edge[rows]
    f_lo, f_hi = x[rows, k] - level, x[rows, k + 1] - level
    nodes, base = _window(x, rows, k.astype(float), last)
    nodes = nodes - level[:, None]
    lo = (k - base).astype(float)
    s = lo - f_lo / (f_hi - f_lo)
    for _ in range(_NEWTON_ITERATIONS):
        value, slope = _cubic(nodes, s)
        s = np.clip(s - value / np.where(slope != 0.0, slope, 1.0), lo, lo + 1.0)
    return base + s


def _cubic(y: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cubic through (0, y0), (1, y1), (2, y2), (3, y3) and its derivative at ``s`` (Newton's forward form)."""
    d1 = y[:, 1] - y[:, 0]
    d2 = y[:, 2] - 2.0 * y[:, 1] + y[:, 0]
    d3 = y[:, 3] - 3.0 * y[:, 2] + 3.0 * y[:, 1] - y[:, 0]
    value = y[:, 0] + s * (d1 + (s - 1.0) * (d2 / 2.0 + (s - 2.0) * d3 / 6.0))
    slope = d1 + d2 * (2.0 * s - 1.0) / 2.0 + d3 * (3.0 * s * s - 6.0 * s + 2.0) / 6.0
    return value, slope
