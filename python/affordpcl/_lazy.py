"""Package exports loaded on first use (PEP 562), so that importing a package for one light
name does not import every heavy library its other modules need: `affordpcl --help` builds
every verb's parser, and the verbs read option choices from `evaluate` and `bayes`, whose
other modules pull in scikit-learn and pgmpy (2-3 s before anything happens)."""

from __future__ import annotations

import importlib


def lazy_exports(package: str, exports: dict[str, str]):
    """(__getattr__, __dir__) for a package whose names `exports` maps to their submodule."""

    def __getattr__(name: str):
        if name not in exports:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{exports[name]}"), name)
        globals_of_package = importlib.import_module(package).__dict__
        globals_of_package[name] = value  # later look-ups skip this function
        return value

    def __dir__() -> list[str]:
        return sorted(exports)

    return __getattr__, __dir__
