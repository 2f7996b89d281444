"""Public names of a package imported on first use (PEP 562), one mechanism for every package that re-exports.

``launchopt --help`` and the one-decision study path need not import what they do not use (CasADi,
the NLP machinery, the process pools): a package lists its names and the submodule each lives in,
and :func:`lazy_exports` gives it the module ``__getattr__`` and ``__dir__`` that import a
submodule when one of its names is first read and keep the value in the package.
"""

from __future__ import annotations

from typing import Callable, Mapping


def lazy_exports(package: str, names: Mapping[str, str], namespace: dict) -> tuple[Callable, Callable]:
    """``(__getattr__, __dir__)`` for the package ``package`` whose globals are ``namespace``.

    ``names`` maps each public name to its submodule, relative (``".model"``).
    """

    def __getattr__(name: str):
        module = names.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        # __import__, not importlib.import_module: the same import, and one that -X importtime reports
        value = getattr(__import__(module.lstrip("."), namespace, None, [name], len(module) - len(module.lstrip("."))), name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(namespace) | set(names))

    return __getattr__, __dir__
