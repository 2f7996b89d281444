"""Optional compilation of CasADi Functions to C, cached on disk.

``compiled(function)`` generates C code for a Function, compiles it with the
system C compiler into a shared library kept in a cache folder, and loads it
with ``casadi.external``. The library is named by a hash of the Function's
serialisation, so a changed model or grid gets a new library and an unchanged
one is compiled once per machine. Single simulations compile only with
``LAUNCHOPT_JIT=1`` (or ``enable=True``); :func:`launchopt.simulate_many`
compiles by default from 1,000 launches (``LAUNCHOPT_JIT=0`` turns that
off). Without a C compiler, or if compiling fails, the interpreted Function
is returned and a one-line notice is printed once.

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
import numpy as np

__all__ = ["compiled", "compiled_as", "jit_enabled", "jit_setting", "compiler_available", "cache_directory", "evaluate"]

_NOTICED: set[str] = set()
#: Optimisation flags (-O3 rather than -O2: BENCHMARKS.md). -ffp-contract=off: no fused
#: multiply-adds (GCC fuses them by default where the CPU has them, e.g. aarch64), so that the
#: compiled results are the interpreted ones' operations in the same order; no -march=native or
#: -ffast-math for the same reason.
_FLAGS = ("-O3", "-ffp-contract=off")


def jit_setting() -> bool | None:
    """``LAUNCHOPT_JIT``: True for 1/true/yes/on, False for 0/false/no/off, None when unset (or not understood)."""
    value = os.environ.get("LAUNCHOPT_JIT", "").strip().lower()
    if value in {"1", "true", "yes", "on"}:
        return True
    if value in {"0", "false", "no", "off"}:
        return False
    if value:
        _notice(f"LAUNCHOPT_JIT={value!r} is not one of 1/true/yes/on or 0/false/no/off: ignored")
    return None


def jit_enabled() -> bool:
    """True when ``LAUNCHOPT_JIT`` is set to 1/true/yes/on."""
    return jit_setting() is True


def compiler_available() -> bool:
    """A C compiler was found (``$CC``, cc, gcc or clang)."""
    return _compiler() is not None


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
    if _compiler() is None:
        _notice("no C compiler found (set CC): using interpreted CasADi functions")
        return function
    return compiled_as(function.name(), function.serialize(), lambda: function, enable=True)


def compiled_as(name: str, identity: str, build, enable: bool | None = None) -> ca.Function:
    """The Function ``build()`` would return (named ``name``), compiled to C, from the disk cache when there.

    As :func:`compiled`, but the library is named by a hash of ``identity``,
    a text the caller gives that determines the Function (the serialisation of
    the smaller Functions it is made of, and the layout around them), so that a
    Function whose own serialisation is costly (a large map: ~40 ms) is neither
    serialised nor even built when its library is on disk. ``build`` is called
    only to compile it, or when it cannot be compiled (the interpreted Function).
    """
    if not (jit_enabled() if enable is None else enable):
        return build()
    compiler = _compiler()
    if compiler is None:
        _notice("no C compiler found (set CC): using interpreted CasADi functions")
        return build()
    key = hashlib.sha256((identity + " ".join(_FLAGS) + ca.__version__).encode()).hexdigest()[:20]
    directory = cache_directory()
    library = directory / f"{name}_{key}.so"
    if not library.exists():
        function = build()
        try:
            _build(function, name, key, directory, library, compiler)
        except (OSError, subprocess.SubprocessError, RuntimeError) as exc:  # SubprocessError: failed or timed out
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
            [compiler, *_FLAGS, "-fPIC", "-shared", str(Path(work) / source), "-o", str(partial), "-lm"],
            check=True, capture_output=True, timeout=300,
        )
        os.replace(partial, library)  # atomic: a reader never loads half a library


def evaluate(function: ca.Function, *args) -> list[np.ndarray]:
    """Numeric call of a dense ``function`` with numpy in and out, without DM conversions.

    ``function(*args)`` returns DMs, and turning a DM into numpy goes through a
    Python list of its elements. This evaluates through ``Function.buffer``
    into numpy arrays instead; the arithmetic is the same call, so the results
    are exactly those of ``function(*args)`` (tests/test_compiled.py).

    Parameters
    ----------
    function : casadi.Function
        Dense inputs and outputs.
    *args : array-like
        One per input, of the input's shape exactly (a scalar for 1 x 1, a 1-D
        array for a column); no broadcasting.

    Returns
    -------
    list of numpy.ndarray
        The outputs, each of the output's 2-D shape.
    """
    buffer, trigger = function.buffer()
    keep = []  # the buffer holds raw pointers: the arrays must outlive trigger()
    for i, value in enumerate(args):
        rows, cols = function.size_in(i)
        array = np.asarray(value, dtype=float)
        if array.size != rows * cols:
            raise ValueError(f"{function.name()} input {i}: expected {rows} x {cols} values, got shape {array.shape}")
        column_major = np.ascontiguousarray(array.reshape(rows, cols).T)
        keep.append(column_major)
        buffer.set_arg(i, memoryview(column_major))
    outputs = []
    for i in range(function.n_out()):
        rows, cols = function.size_out(i)
        out = np.empty((cols, rows))
        outputs.append(out)
        buffer.set_res(i, memoryview(out))
    from .errors import raise_noted_interrupt, reraise_interrupt  # errors imports nothing of launchopt

    try:
        trigger()
    except RuntimeError as exc:
        reraise_interrupt(exc)
        raise
    raise_noted_interrupt()  # a signal CasADi caught and recovered from (a retried cvodes step)
    del buffer, keep
    return [out.T for out in outputs]
