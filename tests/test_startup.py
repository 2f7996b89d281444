"""``launchopt --help`` does not load the heavy libraries (issue 17, item 3; timing is the benchmark's job)."""

from __future__ import annotations

import subprocess
import sys


def test_help_imports_neither_matplotlib_nor_pint():
    code = ("import sys, contextlib, io\n"
            "from launchopt.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n        main(['--help'])\n    except SystemExit:\n        pass\n"
            "print(','.join(m for m in ('matplotlib', 'pint', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "", f"loaded for --help: {out}"


def test_the_public_api_is_still_there():
    import launchopt

    for name in launchopt.__all__:
        assert getattr(launchopt, name) is not None
