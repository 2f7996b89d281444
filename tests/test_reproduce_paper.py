"""scripts/reproduce_paper.py: case D's figures are the paper's Figs. 5-7, and --out follows the CLI's refuse-or---force rule."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import ROOT

SCRIPT = ROOT / "scripts" / "reproduce_paper.py"
PNG = b"\x89PNG\r\n\x1a\n"


def _run(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True, timeout=300)


def test_writes_case_u_figs_2_to_4_and_case_d_figs_5_to_7_and_refuses_to_overwrite(tmp_path):
    out = tmp_path / "paper"
    done = _run("--out", out)
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in (out / "case_u").iterdir()) == ["comparison.json", "fig2_speeds.png", "fig3_trajectory.png", "fig4_forces.png"]
    assert sorted(p.name for p in (out / "case_d").iterdir()) == ["comparison.json", "fig5_speeds.png", "fig6_trajectory.png", "fig7_forces.png"]
    for figure in [*(out / "case_u").glob("*.png"), *(out / "case_d").glob("*.png")]:
        assert figure.read_bytes()[:8] == PNG
    assert json.loads((out / "case_d" / "comparison.json").read_text())["case_d"]["half_time_s"] > 6.0
    before = (out / "case_d" / "fig5_speeds.png").stat().st_mtime_ns
    again = _run("--out", out)  # like the CLI: a non-empty --out is refused, before any work
    assert again.returncode == 2 and "--force" in again.stderr and "Traceback" not in again.stderr
    assert (out / "case_d" / "fig5_speeds.png").stat().st_mtime_ns == before
    assert _run("--out", out, "--force").returncode == 0  # launchopt's own folder: replaced


def test_force_never_replaces_a_folder_launchopt_did_not_write(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    done = _run("--out", tmp_path / "mine", "--force")
    assert done.returncode == 2 and "not written by launchopt" in done.stderr
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep"
