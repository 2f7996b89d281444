"""Hypothesis strategies shared by the property tests."""

from __future__ import annotations

from hypothesis import strategies as st


@st.composite
def obstacles(draw) -> list[dict]:
    """One obstacle of a scenario file: a line, a block or a terrain ridge, 60-200 m downwind, 4-22 m high (SI numbers)."""
    kind = draw(st.sampled_from(["line", "block", "terrain"]))
    distance, height = draw(st.floats(60.0, 200.0)), draw(st.floats(4.0, 22.0))
    if kind == "terrain":
        return [{"name": "ridge", "type": "terrain", "distances": [distance * 0.4, distance, distance + 30.0],
                 "heights": [0.0, height * 0.7, height]}]
    return [{"name": kind, "distance": distance, "width": 0.0 if kind == "line" else draw(st.floats(5.0, 40.0)), "height": height}]
