"""``launchopt study``: the example studies run (reduced), exit codes, progress (bar or log lines), one-line errors."""

from __future__ import annotations

import argparse
import copy
import csv
import json
from pathlib import Path

import pytest
import yaml

from launchopt.cli import study as cli_study
from launchopt.scenario import read_yaml

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = {
    # The examples, reduced to a few points so CI runs them; their full-size charts were checked by eye.
    "study_wind_sweep.yaml": lambda s: s["grid"].update({"wind.speed": {"start": "0 kn", "stop": "16 kn", "num": 3}, "balloon.inert_mass": ["775 kg", "825 kg"]}),
    "study_monte_carlo.yaml": lambda s: s["monte_carlo"].update(samples=12),
}


def _parse(argv):
    parser = argparse.ArgumentParser(prog="launchopt")
    cli_study.add_parser(parser.add_subparsers(dest="command"))
    return parser.parse_args(argv)


def _reduced(name, tmp_path):
    data = read_yaml(ROOT / "problems" / name)
    EXAMPLES[name](data["study"])
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_example_studies_run_reduced(name, tmp_path, capsys):
    out = tmp_path / "out"
    assert cli_study.run(_parse(["study", str(_reduced(name, tmp_path)), "--out", str(out), "--workers", "1"])) == 0
    printed = capsys.readouterr()
    assert "succeeded, 0 failed" in printed.out
    lines = printed.err.splitlines()  # stderr is not a terminal: progress lines, no bar
    assert lines and all(line.startswith("launchopt study: ") for line in lines) and "\r" not in printed.err
    assert "(100 %), 0 failed, " in lines[-1] and lines[-1].endswith("done")
    record = json.loads((out / "study.json").read_text())
    assert record["status"] == "complete" and record["figures"]
    for figure in record["figures"]:
        assert (out / figure).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    if "monte_carlo" in name:
        assert "P(ground contact)" in printed.out and record["estimate"]["trials"] == 12


def test_failed_points_exit_1_and_resume_exits_like_the_run(case_u_path, tmp_path, capsys):
    data = {**read_yaml(case_u_path), "study": {"grid": {"balloon.inert_mass": ["780 kg", "0 kg"]}}}
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(data))
    args = ["study", str(path), "--out", str(tmp_path / "out"), "--workers", "1", "--no-plots"]
    assert cli_study.run(_parse(args)) == 1
    assert "first failure: point 1: " in capsys.readouterr().out
    assert cli_study.run(_parse(args)) == 2  # busy --out
    assert "--resume" in capsys.readouterr().err
    assert cli_study.run(_parse(args + ["--resume", "--quiet"])) == 1
    assert capsys.readouterr().out == ""
    with open(tmp_path / "out" / "results.csv", newline="") as handle:
        assert [row["success"] for row in csv.DictReader(handle)] == ["True", "False"]


@pytest.mark.parametrize(
    "edit, text",
    [
        (lambda d: d["study"]["grid"].update({"wind.sped": [1.0]}), "did you mean 'wind.speed'"),
        (lambda d: d["study"].update(task="min_fool"), "did you mean 'min_fuel'"),
        (lambda d: d["wind"].update(speed="11 kg"), "wind.speed"),
    ],
    ids=["unknown key", "unknown task", "bad base"],
)
def test_bad_study_file_is_one_line_and_exit_2(case_u_path, tmp_path, capsys, edit, text):
    data = {**copy.deepcopy(read_yaml(case_u_path)), "study": {"grid": {"wind.speed": ["6 kn"]}}}
    edit(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    assert cli_study.run(_parse(["study", str(path), "--out", str(tmp_path / "o")])) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and text in err[0] and str(path) in err[0]
    assert not (tmp_path / "o").exists()


def test_argument_errors(case_u_path, tmp_path, capsys):
    assert cli_study.run(_parse(["study", "x.yaml", "--out", str(tmp_path), "--workers", "0"])) == 2
    assert "--workers" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:
        _parse(["study", "x.yaml", "--out", "o", "--workers", "2", "--scheduler", "tcp://h:8786"])
    assert info.value.code == 2


def test_progress_bar_shows_count_and_eta_when_asked(case_u_path, tmp_path, capsys):
    pytest.importorskip("tqdm")
    from launchopt.studies import run_study, study_from_dict

    study = study_from_dict({**read_yaml(case_u_path), "study": {"grid": {"wind.speed": ["6 kn", "8 kn", "11 kn"]}}})
    run_study(study, tmp_path / "out", workers=1, chunk_size=1, progress=True, figures=False)
    err = capsys.readouterr().err
    assert "3/3" in err and ("pt/s" in err or "s/pt" in err) and "<" in err  # count, rate, elapsed<remaining (ETA)
    assert "0 failed" in err and study.name in err  # failures, and the whole name (it was cut at 30 characters)
    run_study(study, tmp_path / "quiet", workers=1, progress=False, figures=False)
    assert capsys.readouterr().err == ""


def test_workers_are_capped_at_the_cpus_with_a_notice(case_u_path, tmp_path, capsys):
    from launchopt.studies.execute import available_cpus

    data = {**read_yaml(case_u_path), "study": {"grid": {"wind.speed": ["6 kn", "8 kn", "11 kn", "14 kn"]}}}
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert cli_study.run(_parse(["study", str(path), "--out", str(out), "--workers", "1000", "--chunk-size", "1", "--quiet", "--no-plots"])) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"launchopt: notice: --workers 1000 capped at the {available_cpus()} CPU(s) available"]
    assert json.loads((out / "study.json").read_text())["runs"][0]["workers"] <= available_cpus()
