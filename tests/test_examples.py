"""Every example README shows runs as written and exits as README says (issue 13, item 6).

The commands and their exit codes are read from README's table "Every example and
its exit code"; the table itself must cover every file in problems/ and every
``$ launchopt ...`` line README shows, so an example cannot go untested.
"""

from __future__ import annotations

import csv
import json
import re
import shlex
from pathlib import Path

import pytest

from launchopt.cli import main
from launchopt.status import STATUSES, markdown_table

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _examples() -> list[tuple[str, int]]:
    section = README.split("## Every example and its exit code", 1)[1].split("\n## ", 1)[0]
    rows = re.findall(r"^\| [^|]+ \| `(launchopt [^`]+)` \| (\d) \|$", section, flags=re.M)
    return [(command, int(code)) for command, code in rows]


EXAMPLES = _examples()


def test_the_table_covers_every_problem_and_every_shown_command():
    assert len(EXAMPLES) >= 8
    commands = " ".join(c for c, _ in EXAMPLES)
    for path in sorted((ROOT / "problems").iterdir()):
        assert f"problems/{path.name}" in commands, f"{path.name} has no example row in README"
    shown = re.findall(r"^\$ (launchopt .+)$", README, flags=re.M)
    for command in shown:
        assert command in commands, f"README shows {command!r} without an example row"


def test_readme_status_table_is_the_package_table():
    assert markdown_table() in README


def _check_outputs(out: Path, command: str) -> None:
    summary = out / "summary.json"
    if summary.exists():
        s = json.loads(summary.read_text())
        assert s["status"] in STATUSES and s["status"] != "internal_error", s["status"]
        if s.get("success") is False:
            assert s.get("message"), "a failed result without a message"
    results = out / "results.csv"
    if results.exists():
        with results.open() as handle:
            rows = list(csv.DictReader(handle))
        assert rows
        for row in rows:
            assert row["status"] != "internal_error", row["message"]
            if row["success"] == "False":
                assert row["message"].strip(), f"row {row['index']} failed without a message"


@pytest.mark.parametrize("command, code", EXAMPLES, ids=[c.split()[2].split("/")[-1] for c, _ in EXAMPLES])
def test_example_exits_as_readme_says(command, code, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    argv = shlex.split(command)[1:]
    out = tmp_path / "out"
    argv[argv.index("--out") + 1] = str(out)
    assert main(argv) == code, capsys.readouterr().err
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err and "internal error" not in captured.err
    _check_outputs(out, command)
    if "study_launch_envelope" in command:
        _check_envelope(out)


def _check_envelope(out: Path) -> None:
    # Issue 13's must-show: the 0-kn points are not_reached with the ground-only answer and a message;
    # 2-6 kn up to 850 kg are answered; nothing is an internal error.
    with (out / "results.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    knot = 1852.0 / 3600.0
    for row in rows:
        wind, mass = float(row["wind.speed"]), float(row["balloon.inert_mass"])
        if wind == 0.0 and mass <= 850.0:
            assert row["status"] == "not_reached" and float(row["min_launch_temperature_K"]) > 0.0 and row["message"], row
        if 1.9 * knot < wind < 6.1 * knot and mass <= 850.0:
            assert row["status"] == "success", row
