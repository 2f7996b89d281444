"""The bad-input corpus: every file in tests/bad_inputs/ is refused cleanly.

Each file says in its first three comment lines what it breaks, the key path
the error must name (empty: the file as a whole) and words the message must
contain. Through the Python API it is a ScenarioError (never another
exception) naming the file; through the CLI it is one line on stderr, exit
code 2, no traceback, and no output directory.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import launchopt
from launchopt import ScenarioError
from launchopt.cli import main

CORPUS = sorted((Path(__file__).resolve().parent / "bad_inputs").glob("*.yaml"))


def expectation(path: Path) -> tuple[str, str, str]:
    lines = path.read_bytes().split(b"\n")[:3]
    fields = {}
    for line in lines:
        key, _, value = line.decode("ascii").lstrip("# ").partition(":")
        fields[key] = value.strip()
    return fields["breaks"], fields["expect-key"], fields["expect"]


def test_corpus_is_large_enough():
    assert len(CORPUS) >= 30


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_api_raises_scenario_error(path):
    _, key_path, words = expectation(path)
    with pytest.raises(ScenarioError) as info:
        launchopt.load_scenario(path)
    message = str(info.value)
    assert str(path) in message
    assert words in message, message
    assert "\n" not in message
    assert (info.value.key_path or "") == key_path, message


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_cli_prints_one_line_and_exits_2(path, tmp_path, capsys):
    _, _, words = expectation(path)
    out = tmp_path / "out"
    assert main(["simulate", str(path), "--out", str(out)]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and words in lines[0] and "Traceback" not in captured.err
    assert captured.out == ""
    assert not out.exists()
