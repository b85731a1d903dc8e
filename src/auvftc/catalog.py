"""What the package ships, for Python and the `auvftc list` commands alike.

`list_scenarios`, `list_vehicles`, `list_campaigns` and `list_components` return plain
dicts (name → description or details); `auvftc list scenarios|vehicles|campaigns|components`
prints the same.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

__all__ = ["list_scenarios", "list_vehicles", "list_campaigns", "list_components", "bundled_campaign_dir"]


def list_scenarios() -> dict[str, str]:
    """Bundled scenario names → one-line descriptions (load one with `auvftc.load_scenario(name)`)."""
    from .scenario import list_scenarios as _list

    return _list()


def list_vehicles() -> dict[str, dict]:
    """Bundled vehicle keys → ``{"name", "dofs", "thrusters", "provenance"}``.

    ``dofs`` are the active DOF names, ``thrusters`` the number of actuators and
    ``provenance`` how many of the file's numbers are published, derived, reconstructed
    or placeholders (each number's source is in the vehicle file).
    """
    from .vehicle import list_vehicles as _keys
    from .vehicle import load_vehicle
    from .vehicle.model import DOF_NAMES

    out = {}
    for key in _keys():
        v = load_vehicle(key)
        c = Counter(item["tag"] for item in v.provenance["items"].values())
        out[key] = {
            "name": v.name,
            "dofs": [DOF_NAMES[i] for i in v.dofs],
            "thrusters": int(v.m),
            "provenance": {tag: c.get(tag, 0) for tag in ("published", "derived", "reconstructed", "placeholder")},
        }
    return out


def bundled_campaign_dir() -> Path:
    return Path(__file__).parent / "campaign" / "bundled"


def list_campaigns() -> dict[str, str]:
    """Bundled campaign names → one-line descriptions (run one with `auvftc campaign run NAME`)."""
    import yaml

    out = {}
    for p in sorted(bundled_campaign_dir().glob("*.yaml")):
        data = yaml.safe_load(p.read_text()) or {}
        desc = str(data.get("description", "")).strip()
        out[p.stem] = desc.splitlines()[0] if desc else ""
    return out


def list_components() -> dict[str, dict[str, str]]:
    """Component kinds (controller, observer, reference, ...) → type name → one-line summary."""
    from .scenario.registry import REGISTRIES

    return {kind: {name: reg.entry(name).summary for name in reg.names()} for kind, reg in sorted(REGISTRIES.items())}
