"""crackscope: stationary crack propagation in a 2-D visco-elastic lattice.

The Python API (docs/python.md), stable from one release to the next::

    RunParams            one lattice run's parameters (the paper's defaults)
    run_point(p, acc)    one crack-speed point by time stepping -> RunResult
    steady               the travelling-wave solver: steady.point(p, V),
                         steady.for_G(p, G_over_G0), steady.curve(p, ...), steady.limits(p)
    sweep(p, name, values, acc, workers=, client=)
                         one parameter swept, on local processes or a Dask client -> Results
    Results              rows of results: .records(), .to_csv()
    static_tip_stress(p) the static tip stress sigma_M/sigma0 and k2

Each name is imported when first used, so ``import crackscope`` loads neither numpy
nor numba.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

#: public name -> the module that defines it
_HOME = {"RunParams": "params", "run_point": "run", "RunResult": "run", "sweep": "batch",
         "Results": "batch", "static_tip_stress": "static", "steady": None}
__all__ = ["__version__", *_HOME]


def __getattr__(name: str):
    if name not in _HOME:
        raise AttributeError(f"module 'crackscope' has no attribute {name!r}")
    if _HOME[name] is None:  # a module of the API itself
        return importlib.import_module(f".{name}", __name__)
    value = getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
