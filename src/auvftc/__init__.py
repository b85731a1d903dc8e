"""auvftc: fault-tolerant trajectory-tracking control of underwater vehicles.

>>> from auvftc import load_scenario, simulate
>>> result = simulate(load_scenario("pd_bluerov2_helix"))   # doctest: +SKIP
"""

__version__ = "0.1.0"

from .scenario import ScenarioError, list_scenarios, load_scenario, simulate  # noqa: E402
from .simulation import Result  # noqa: E402

__all__ = ["load_scenario", "list_scenarios", "simulate", "Result", "ScenarioError", "__version__"]
