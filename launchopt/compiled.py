"""Optional compilation of CasADi Functions to C, cached on disk.

``compiled(function)`` generates C code for a Function, compiles it with the
system C compiler into a shared library kept in a cache folder, and loads it
with ``casadi.external``. The library is named by a hash of the Function's
serialisation, so a changed model or grid gets a new library and an unchanged
one is compiled once per machine. It is opt-in: set ``LAUNCHOPT_JIT=1`` (or
pass ``enable=True``). Without a C compiler, or if compiling fails, the
interpreted Function is returned and a one-line notice is printed once.

Cache folder: ``$LAUNCHOPT_CACHE``, else ``~/.cache/launchopt``.
"""

from __future__ import annotations

import functools
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import casadi as ca

__all__ = ["compiled", "jit_enabled", "cache_directory"]

_NOTICED: set[str] = set()


def jit_enabled() -> bool:
    """True when ``LAUNCHOPT_JIT`` is set to 1/true/yes."""
    return os.environ.get("LAUNCHOPT_JIT", "").strip().lower() in {"1", "true", "yes", "on"}


def cache_directory() -> Path:
    return Path(os.environ.get("LAUNCHOPT_CACHE") or Path.home() / ".cache" / "launchopt")


def _notice(message: str) -> None:
    if message not in _NOTICED:
        _NOTICED.add(message)
        print(f"launchopt: notice: {message}", file=sys.stderr)


@functools.lru_cache(maxsize=1)
def _compiler() -> str | None:
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")


def compiled(function: ca.Function, enable: bool | None = None) -> ca.Function:
    """``function`` compiled to C and loaded from the disk cache, or ``function`` itself.

    Parameters
    ----------
    function : casadi.Function
        Any Function CasADi can generate C code for (SX, or MX of SX parts).
    enable : bool, optional
        Compile; default :func:`jit_enabled`.
    """
    if not (jit_enabled() if enable is None else enable):
        return function
    compiler = _compiler()
    if compiler is None:
        _notice("no C compiler found (set CC): using interpreted CasADi functions")
        return function
    key = hashlib.sha256(function.serialize().encode()).hexdigest()[:20]
    name = function.name()
    directory = cache_directory()
    library = directory / f"{name}_{key}.so"
    if not library.exists():
        try:
            _build(function, name, key, directory, library, compiler)
        except (OSError, subprocess.CalledProcessError, RuntimeError) as exc:
            _notice(f"could not compile {name} ({exc.__class__.__name__}): using the interpreted function")
            return function
    return ca.external(name, str(library))


def _build(function: ca.Function, name: str, key: str, directory: Path, library: Path, compiler: str) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=directory) as work:
        source = f"{name}_{key}.c"
        generator = ca.CodeGenerator(source, {"with_header": False})
        generator.add(function)
        generator.generate(work + os.sep)
        partial = Path(work) / f"{name}_{key}.so"
        subprocess.run(
            [compiler, "-O2", "-fPIC", "-shared", str(Path(work) / source), "-o", str(partial), "-lm"],
            check=True, capture_output=True, timeout=300,
        )
        os.replace(partial, library)  # atomic: a reader never loads half a library
