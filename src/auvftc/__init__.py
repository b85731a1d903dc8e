"""auvftc: fault-tolerant trajectory-tracking control of underwater vehicles.

>>> from auvftc import load_scenario, simulate
>>> result = simulate(load_scenario("pd_bluerov2_helix"))   # doctest: +SKIP
>>> fast = load_scenario("s003_pd").with_({"timing.duration": 20.0})   # doctest: +SKIP

The names below are imported on first use, so ``import auvftc`` (and the command line's
``--help``) stays quick.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_LAZY = {
    "load_scenario": ".scenario",
    "ScenarioError": ".scenario",
    "Scenario": ".scenario",
    "simulate": ".scenario",
    "Result": ".simulation",
    "list_scenarios": ".catalog",
    "list_vehicles": ".catalog",
    "list_campaigns": ".catalog",
    "list_components": ".catalog",
}

__all__ = [*_LAZY, "__version__"]


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'auvftc' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
