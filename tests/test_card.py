"""The launch card (launchopt/card.py): one A4 page for success, infeasible and not reached, the verdict in its text artists.

The results are real optimisations of the powerline example: as given (success), at
900 kg (infeasible: back on the ground before the line even at 120 degC) and in calm
air over a 60-s horizon (the line is never reached: not_reached, with the ground-only
answer, which the card must not present as the answer).
"""

from __future__ import annotations

import copy
import re

import pytest
import yaml

import launchopt
from launchopt.card import launch_card, write_launch_card
from launchopt.cli import main
from launchopt.scenario import read_yaml, scenario_from_dict

from conftest import ROOT

POWERLINE = ROOT / "problems" / "powerline_min_temperature.yaml"


def _scenario(edit=None):
    data = copy.deepcopy(read_yaml(POWERLINE))
    if edit:
        edit(data)
    return scenario_from_dict(data, source=str(POWERLINE))


CASES = {
    "success": lambda d: None,
    "infeasible": lambda d: d["balloon"].update(inert_mass="900 kg"),
    "not_reached": lambda d: (d["wind"].update(speed="0 kn"), d["optimize"].update(max_horizon="60 s")),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def outcome(request):
    scenario = _scenario(CASES[request.param])
    result = launchopt.optimize(scenario)
    assert result.status.value == request.param
    return request.param, scenario, result


def _texts(figure):
    texts = list(figure.texts)
    for ax in figure.axes:
        texts += ax.texts
    return texts


def test_the_card_says_the_verdict_in_the_largest_type(outcome):
    status, scenario, result = outcome
    figure = launch_card(result, scenario)
    assert tuple(round(v, 2) for v in figure.get_size_inches()) == (8.27, 11.69)  # one A4 page
    texts = _texts(figure)
    largest = max(texts, key=lambda t: t.get_fontsize())
    words = " ".join(t.get_text() for t in texts)
    if status == "success":
        kelvin = result.summary()["min_launch_temperature_K"]
        assert largest.get_text() == f"Minimum launch temperature {kelvin - 273.15:.2f} °C"
        assert f"({kelvin:.2f} K)" in words and "clears the ground and every obstacle" in words
        assert "flies 17.0 m" in words
    elif status == "infeasible":
        assert largest.get_text() == "INFEASIBLE" and "Minimum launch temperature: none" in words
        assert "never gets there" in words  # the best flight is on the ground before the line
    else:
        assert largest.get_text() == "NOT REACHED" and "Clearance answer: none" in words
        assert "Ground only:" in words and "Minimum launch temperature:" not in words  # the ground-only answer is no answer
    assert "release temperature" not in words  # one human name
    assert "Assumptions: frozen envelope" in words and "flight until the last obstacle is passed" in words


def test_the_card_is_written_as_png_and_pdf(outcome, tmp_path):
    status, scenario, result = outcome
    png, pdf = write_launch_card(result, scenario, tmp_path)
    assert (png.name, pdf.name) == ("launch_card.png", "launch_card.pdf")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and pdf.read_bytes()[:5] == b"%PDF-"
    assert len(re.findall(rb"/Type\s*/Page(?!s)", pdf.read_bytes())) == 1  # one printable page


def test_optimize_writes_the_card_for_an_infeasible_launch(tmp_path, capsys):
    path = tmp_path / "heavy.yaml"
    data = read_yaml(POWERLINE)
    data["balloon"]["inert_mass"] = "900 kg"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert main(["optimize", str(path), "--out", str(out)]) == 1
    printed = capsys.readouterr().out
    assert printed.startswith("minimum launch temperature: NOT SUCCESSFUL (infeasible)")
    assert "release temperature" not in printed and "launch_card.pdf, launch_card.png" in printed
    assert (out / "launch_card.png").read_bytes()[:4] == b"\x89PNG" and (out / "launch_card.pdf").read_bytes()[:5] == b"%PDF-"
    assert main(["optimize", str(path), "--out", str(tmp_path / "bare"), "--no-plots", "--quiet"]) == 1
    assert not (tmp_path / "bare" / "launch_card.png").exists()
