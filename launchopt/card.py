"""The launch card: one printable A4 page for the pilot, written by ``launchopt optimize``.

From top to bottom: the verdict in the largest type on the page (the answer
when there is one; INFEASIBLE, NOT REACHED, NOT VERIFIED or NO ANSWER when
there is not), site, wind and balloon, the answer (minimum launch temperature
in °C and K, propane), the burn plan as a timeline of burner counts with times,
the flight with the obstacles to scale and the margins achieved, the
verification verdict, and the assumptions in plain words (frozen or open
envelope, horizon, reaction delay).

:func:`launch_card` draws it on a Figure; :func:`write_launch_card` writes
``launch_card.png`` and ``launch_card.pdf`` atomically.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from .constants import FOOT, KNOT, ZERO_CELSIUS
from .labels import human_text
from .plots import plot_clearance, save_figure

__all__ = ["launch_card", "write_launch_card", "CARD_NAMES", "headline"]

CARD_NAMES = ("launch_card.png", "launch_card.pdf")
_A4 = (8.27, 11.69)  # inches, portrait
_GREEN, _AMBER, _RED = "#1b7a36", "#b86e00", "#b3121b"
_TASKS = {"min_launch_temperature": "minimum launch temperature", "min_fuel": "least propane"}
_WIDTH = 100  # characters of body text across the page
_VERDICT, _ANSWER, _HEADING, _BODY = 30, 20, 10.5, 8.5  # font sizes [pt]: the verdict is the largest on the page


def _celsius(kelvin: float | None, digits: int = 1) -> str:
    return "n/a" if kelvin is None else f"{kelvin - ZERO_CELSIUS:.{digits}f} °C"


def _plan_text(burns) -> str:
    return "; ".join(f"{b.burners} burner{'s' if b.burners > 1 else ''} {b.start:g}–{b.end:g} s" for b in burns)


def headline(result) -> tuple[str, str, str]:
    """The card's verdict: (largest line, the line under it, colour)."""
    s = result.summary()
    status, plan = s["status"], result.pilot_plan
    if s["success"]:
        if s["task"] == "min_launch_temperature":
            kelvin = s["min_launch_temperature_K"]
            return (f"Minimum launch temperature {_celsius(kelvin, 2)}", f"{kelvin:.2f} K; the flight from it, re-simulated, "
                    "clears the ground and every obstacle", _GREEN)
        if plan is not None and not plan.clears:
            return "PILOT PLAN NOT CLEAR", "the continuous optimum clears, the whole-burner plan does not: see the message", _AMBER
        burns = _plan_text(plan.burns) if plan is not None and plan.burns else "no burn needed"
        return f"Burn: {burns}", f"launch at {_celsius(s['release_temperature_K'], 2)}; the plan, re-simulated, clears every obstacle", _GREEN
    if status == "not_reached":
        return "NOT REACHED", "an obstacle is never reached within the longest flight: there is no clearance answer", _AMBER
    if status == "infeasible":
        return "INFEASIBLE", "no launch clears every obstacle within the limits: do not launch into this", _RED
    if status == "verification_failed" and getattr(result, "robust", None) is not None:
        return "NOT VERIFIED", "the answer fails its verification (scan or Monte Carlo) over the uncertainty: do not use it", _RED
    if status == "verification_failed":
        return "NOT VERIFIED", "the optimum fails its re-simulation: do not use it", _RED
    return "NO ANSWER", f"the solver failed ({status}): do not use this card", _RED


def _robust_words(robust: dict) -> str:
    """The verdict's second line for a robust answer: what it holds for, and its verification."""
    low, high = robust["risk_interval"]
    if robust["method"] == "worst_case":
        return (f"for every value of the uncertainty ({robust['scan_points']} scanned, none strikes); "
                f"Monte Carlo P(strike) {robust['risk_estimate']:.3g} [{low:.3g}, {high:.3g}]")
    return f"P(strike) at most {robust['risk']:g}: Monte Carlo {robust['risk_estimate']:.3g} [{low:.3g}, {high:.3g}] of {robust['verification_samples']}"


def _robust_lines(result, scenario) -> list[str]:
    """What a robust answer holds for: the method, its scenarios, the binding one and the verification."""
    if getattr(result, "robust", None) is None:
        return []
    uncertainty = scenario.optimize.uncertainty
    s = result.summary()["robust"]
    lines = [f"Uncertain: {uncertainty.describe()}.",
             f"Robust ({s['method'].replace('_', ' ')}): one plan for {len(s['scenarios'])} scenarios of the uncertainty, "
             "flown the same whatever happens (open loop)."]
    worst = ", ".join(f"{k} {uncertainty.shown(k, v)}" for k, v in s["worst_scenario"].items())
    if worst:
        lines.append(("Binding scenario" if s["method"] == "worst_case" else "Tightest of the verification's launches") + f": {worst}.")
    if s["risk_estimate"] is not None:
        low, high = s["risk_interval"]
        lines.append(f"Verified on {s['verification_samples']} fresh launches: P(strike) {s['risk_estimate']:.4g}, "
                     f"{100 * s['confidence']:g} % interval [{low:.4g}, {high:.4g}]"
                     + ("" if s["risk"] is None else f" (allowed {s['risk']:g}; designed for {s['design_risk']:.4g})") + ".")
    return lines


def _conditions(scenario) -> list[str]:
    site, wind, balloon, burners = scenario.site, scenario.wind, scenario.balloon, scenario.burners
    altitude = site.pressure_altitude
    profile = wind.profile.value
    where = {"uniform": "at every height", "linear": "at the ground, rising with height", "power_law": f"at {wind.reference_height:g} m",
             "shelter": f"above the {wind.shelter_height:g}-m shelter"}.get(profile, "")
    lines = [
        f"Site: pressure {site.pressure / 100.0:.0f} hPa (pressure altitude {altitude:.0f} m, {altitude / FOOT:.0f} ft), "
        f"ambient {_celsius(site.temperature)}",
        f"Wind: {wind.speed / KNOT:.1f} kn ({wind.speed:.2f} m/s) {where} ({profile} profile)",
        f"Balloon: envelope {balloon.envelope_volume:.0f} m³, {balloon.envelope_diameter:g} m across; inert mass "
        f"{balloon.inert_mass:.0f} kg; burners: " + (f"{burners.count} × {burners.power / 1e6:g} MW at {100 * burners.efficiency:.0f} %"
                                                    if burners.count else "none"),
    ]
    return lines


def _answer(result) -> list[str]:
    s = result.summary()
    if s["status"] == "not_reached":
        ground = s["min_launch_temperature_K"] if s["task"] == "min_launch_temperature" else None
        lines = ["Clearance answer: none (the obstacle is not reached)."]
        if ground is not None:
            lines.append(f"Ground only: {_celsius(ground, 2)} ({ground:.2f} K) keeps the balloon off the ground over that flight; "
                         "it says nothing about the obstacle.")
        return lines
    lines = []
    if s["task"] == "min_launch_temperature":
        kelvin = s["min_launch_temperature_K"]
        lines.append("Minimum launch temperature: " + ("none" if kelvin is None else f"{_celsius(kelvin, 2)} ({kelvin:.2f} K)"))
    else:
        lines.append(f"Launch temperature: {_celsius(s['release_temperature_K'], 2)} (given)")
    if s["burn_plan"] or s["task"] == "min_fuel":
        plan, best = s["burn_plan_fuel_kg"], s["fuel_kg"]
        lines.append("Propane: " + ("n/a" if plan is None else f"{plan:.2f} kg for the pilot plan")
                     + ("" if best is None else f" ({best:.2f} kg for the continuous optimum)"))
    flight = s["flight_time_s"]
    if flight is not None and s["success"]:
        lines.append(f"Flight considered: {flight:.0f} s after release")
    return lines


def _margins(result, shown) -> list[str]:
    """Per obstacle: what it needs, and what the flight shown on the card does there."""
    flight, _, checks = shown
    lines = []
    for o in result.summary()["obstacles"]:
        name, top, required = o["name"], o.get("height_m"), o["required_m"]
        check = None if checks is None else checks.check(name)
        achieved = None if check is None else check.achieved
        head = f"{name} at {o['distance_m']:.0f} m" + ("" if top is None else f", {top:.1f} m high") + f": needs {required:.1f} m; "
        if flight is not None and float(np.max(flight.x)) < o["distance_m"]:
            end = float(flight.x[-1])
            ends = f"it ends on the ground at {end:.0f} m" if float(flight.z[-1]) <= 0.05 else f"it ends at {end:.0f} m"
            lines.append(head + f"the flight shown never gets there ({ends})")
        elif achieved is None or not np.isfinite(achieved):
            lines.append(head + "not reached")
        else:
            above = "" if top is None else f", {achieved - top:.1f} m above its top"
            short = "" if achieved >= required - 0.005 else f" — {required - achieved:.1f} m SHORT"
            lines.append(head + f"flies {achieved:.1f} m ({achieved / FOOT:.0f} ft){above}{short}")
    return lines


def _verification(result) -> str:
    s = result.summary()
    v, plan = s["verification"], s["burn_plan_verification"]
    if v is None:
        text = "Verification: nothing to verify (no launch meets the constraints)."
    elif s["status"] == "not_reached":
        text = ("Verification: the ground-only answer's flight, re-simulated with cvodes, stays off the ground "
                f"(worst violation {v['max_violation_m'] or 0.0:.3f} m); the obstacle is not reached, so nothing is verified against it.")
    elif v["clears"]:
        text = (f"Verification: re-simulated with cvodes, the flight clears the ground and every obstacle "
                f"(worst violation {v['max_violation_m'] or 0.0:.3f} m, tolerance {v['tolerance_m']:g} m).")
    else:
        worst = v["max_violation_m"]
        text = f"Verification: FAILS — the re-simulated flight violates a constraint by {'?' if worst is None else f'{worst:.2f}'} m."
    if plan is not None:
        text += " The pilot plan, re-simulated on its own, " + ("clears every constraint." if plan["clears"] else "FAILS a constraint.")
    return text


def _assumptions(result, scenario) -> str:
    settings = scenario.optimize
    frozen = scenario.thermal.model.value == "frozen"
    envelope = ("frozen envelope: its temperature stays as at release (no heat loss, no burner)" if frozen else
                f"open envelope: heated by the burners, losing {scenario.thermal.heat_loss_coefficient:g} W/(m²·K)")
    if settings is not None and settings.auto_horizon(bool(scenario.obstacles)):
        horizon = f"flight until the last obstacle is passed plus {settings.tail:g} s (at most {settings.max_horizon:g} s)"
    else:
        flight = result.summary()["flight_time_s"]
        horizon = "fixed horizon" + ("" if flight is None else f" of {flight:g} s")
    delay = (f"reaction delay {result.reaction_delay:g} s: no burner before it" if scenario.burners.count else "no burner after release")
    margin = result.clearance.margin
    return (f"Assumptions: {envelope}; {horizon}; {delay}; clearance margin {margin:g} m; never exceed "
            f"{_celsius(result.max_envelope_temperature)}; wind, pressure and ambient temperature constant over the launch "
            "(Daidzic's liftoff model). The numbers are only as good as these inputs.")


def _text(figure: Figure, y: float, lines, size: float = _BODY, **style) -> float:
    """Write wrapped ``lines`` from height ``y`` (figure fraction) down; returns the height under them."""
    step = size / 72.0 * 1.35 / figure.get_figheight()
    for line in lines:
        for part in textwrap.wrap(human_text(line, symbols=True), int(_WIDTH * _BODY / size)) or [""]:
            figure.text(0.06, y, part, fontsize=size, va="top", **style)
            y -= step
    return y - 0.3 * step


def _timeline(ax, result, scenario) -> None:
    """Burner count over time: one bar per burn, its count and times above it."""
    burns = result.pilot_plan.burns if result.pilot_plan is not None else ()
    end = result.summary()["flight_time_s"] or max([b.end for b in burns] + [1.0])
    count = max(scenario.burners.count, 1)
    if result.reaction_delay > 0.0:
        ax.axvspan(0.0, result.reaction_delay, facecolor="0.92", hatch="//", edgecolor="0.6", linewidth=0.0)
    for burn in burns:
        ax.bar(burn.start, burn.burners, width=burn.end - burn.start, align="edge", color="tab:orange", edgecolor="black")
        ax.text(0.5 * (burn.start + burn.end), burn.burners + 0.15,
                f"{burn.burners} burner{'s' if burn.burners > 1 else ''}\n{burn.start:g}–{burn.end:g} s",
                ha="center", va="bottom", fontsize=8, fontweight="bold")
    if not burns:
        ax.text(0.5, 0.5, "no burn after release", transform=ax.transAxes, ha="center", va="center", fontsize=_HEADING)
    ax.set_xlim(0.0, end)
    ax.set_ylim(0.0, count + 1.2)
    ax.set_yticks(range(count + 1))
    ax.set_ylabel("burners on")
    ax.set_xlabel("time since release [s]")
    delay = f"; hatched: the {result.reaction_delay:g}-s reaction delay, no burner" if result.reaction_delay > 0.0 else ""
    ax.set_title(f"Burn plan (whole burners{delay})", fontsize=_HEADING, loc="left", fontweight="bold")
    ax.grid(True, axis="x", alpha=0.3)


def _shown(result, scenario):
    """The flight the card shows, its legend label and its checks: what the pilot flies, or the best the balloon can do."""
    plan = result.pilot_plan
    if plan is not None and plan.verification is not None and plan.verification.trajectory is not None:
        return plan.verification.trajectory, "height, pilot plan (re-simulated)", plan.verification
    if result.trajectory is not None:
        ground = result.summary()["status"] == "not_reached"
        return result.trajectory, "height, ground-only answer's flight" if ground else "height (verified re-simulation)", result.verification
    if result.diagnosis is not None and result.diagnosis.trajectory is not None:
        burners = ", burners full on" if scenario.burners.count else ""
        return result.diagnosis.trajectory, f"height at best: launched at {_celsius(result.max_envelope_temperature)}{burners}", result.diagnosis
    return None, "", None


def _flight(ax, result, scenario, shown) -> None:
    """The flight with the obstacles to scale (the continuous optimum dashed beside a pilot plan)."""
    flight, label, _ = shown
    if flight is None:
        ax.text(0.5, 0.5, "no flight to show", transform=ax.transAxes, ha="center", va="center", fontsize=_HEADING)
        ax.set_axis_off()
        return
    robust = getattr(result, "robust", None)
    fan = robust.trajectories if robust is not None else ()
    fan_label = ("every scenario of the robust task ({count}), the same plan" if robust is None or robust.method == "worst_case"
                 else "the NLP's scenarios ({count}): the medians and draws at the design quantile, the same plan")
    plot_clearance(flight, scenario.obstacles, result.clearance.margin, ax, title=None, flight_label=label, fan=fan, fan_label=fan_label)
    if flight is not result.trajectory and result.trajectory is not None and result.pilot_plan is not None:
        ax.plot(result.trajectory.x, result.trajectory.z, color="tab:green", linestyle="--", linewidth=1.0)
        handles = [h for h in ax.get_legend().legend_handles]
        ax.legend(handles=handles + [Line2D([], [], color="tab:green", linestyle="--", linewidth=1.0, label="continuous optimum")],
                  loc="upper center", ncols=2, fontsize="small", frameon=False)
    legend = ax.get_legend()
    legend.set_loc("upper center")
    legend.set_bbox_to_anchor((0.5, -0.5 / (ax.get_position().height * ax.get_figure().get_figheight())))  # below the x label
    ax.set_title("Flight and obstacles to scale", fontsize=_HEADING, loc="left", fontweight="bold")


def launch_card(result, scenario) -> Figure:
    """Draw the launch card of an optimisation ``result`` of ``scenario`` on an A4 Figure."""
    figure = Figure(figsize=_A4)
    s = result.summary()
    figure.text(0.06, 0.975, textwrap.shorten(scenario.name, 80), fontsize=13, fontweight="bold", va="top")
    figure.text(0.06, 0.953, f"Launch card: {_TASKS.get(s['task'], s['task'])}" + (f"  ·  {Path(scenario.source).name}" if scenario.source else ""),
                fontsize=_BODY, va="top", color="0.3")
    big, small, color = headline(result)
    if s["success"] and getattr(result, "robust", None) is not None:
        small = _robust_words(s["robust"])
    failed = not s["success"]
    figure.patches.append(_box(figure, 0.04, 0.845, 0.92, 0.09, color))
    figure.text(0.5, 0.903, big, fontsize=_VERDICT if failed else _ANSWER, fontweight="bold", color=color, ha="center", va="center")
    figure.text(0.5, 0.862, textwrap.shorten(small, 110), fontsize=_BODY + 0.5, ha="center", va="center", color=color)
    y = _text(figure, 0.825, _conditions(scenario))
    y = _text(figure, y, _answer(result), fontweight="bold")
    y = _text(figure, y, _robust_lines(result, scenario), size=_BODY - 0.5)
    if failed:
        y = _text(figure, y, [result.message], color=color)
    if scenario.burners.count:
        timeline = figure.add_axes((0.1, y - 0.14, 0.84, 0.1))
        _timeline(timeline, result, scenario)
        y -= 0.2
    else:
        frozen = scenario.thermal.model.value == "frozen"
        y = _text(figure, y - 0.005, ["Burn plan: no burner" + (" (frozen envelope: its temperature stays as at launch)" if frozen else "")],
                  size=_HEADING, fontweight="bold") - 0.02
    shown = _shown(result, scenario)
    flight = figure.add_axes((0.1, 0.3, 0.84, y - 0.3 - 0.02))
    _flight(flight, result, scenario, shown)
    y = _text(figure, 0.205, ["Margins achieved" + (" by the flight shown:" if not s["success"] else ":")]
              + [f"  {line}" for line in _margins(result, shown)])
    y = _text(figure, y, [_verification(result)], fontweight="bold", color=_GREEN if s["success"] else color)
    _text(figure, y, [_assumptions(result, scenario)], size=_BODY - 0.5, color="0.25")
    return figure


def _box(figure: Figure, x: float, y: float, width: float, height: float, color: str):
    from matplotlib.patches import FancyBboxPatch

    return FancyBboxPatch((x, y), width, height, boxstyle="round,pad=0.005", transform=figure.transFigure, facecolor="white",
                          edgecolor=color, linewidth=2.5, figure=figure)


def write_launch_card(result, scenario, directory: str | Path) -> list[Path]:
    """Write ``launch_card.png`` and ``launch_card.pdf`` (one A4 page) into ``directory``; returns the paths."""
    figure = launch_card(result, scenario)
    return [save_figure(figure, Path(directory) / name, dpi=150) for name in CARD_NAMES]
