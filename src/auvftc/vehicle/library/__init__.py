"""Named vehicles: one YAML file per vehicle in this folder, each citing its sources.

Every numeric item in a vehicle file is ``{value, tag, source, note}`` where `tag`
says what the number is: ``published`` (in a paper or data set named by `source`),
``derived`` (computed from published facts; `note` gives the formula),
``reconstructed`` (a documented reconstruction, `source` names the note) or
``placeholder`` (invented so the model can run). The tags are kept on the loaded
`VehicleModel` as `provenance`, so reports can say which numbers are not published.
"""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, ValidationError, field_validator

from ...actuators import ThrusterConfig, thruster_matrix
from ..model import DOF_SETS, VehicleModel, rigid_body_mass

__all__ = ["load_vehicle", "list_vehicles", "vehicle_from_dict", "VehicleFile"]

Tag = Literal["published", "derived", "reconstructed", "placeholder"]


class Number(BaseModel):
    model_config = ConfigDict(extra="forbid")
    value: float | list[float] | list[list[float]]
    tag: Tag
    source: str
    note: str = ""

    def array(self) -> np.ndarray:
        return np.asarray(self.value, dtype=float)


class RigidBody(BaseModel):
    model_config = ConfigDict(extra="forbid")
    mass: Number
    inertia: Number | None = None
    r_g: Number | None = None


class Damping(BaseModel):
    model_config = ConfigDict(extra="forbid")
    linear: Number
    quadratic: Number | None = None


class Restoring(BaseModel):
    model_config = ConfigDict(extra="forbid")
    weight: Number
    buoyancy: Number
    r_b: Number | None = None


class Thrusters(BaseModel):
    model_config = ConfigDict(extra="forbid")
    kind: Literal["matrix", "geometry", "generalized"]
    matrix: Number | None = None
    positions: Number | None = None
    directions: Number | None = None
    u_min: Number
    u_max: Number
    names: list[str] | None = None


class VehicleFile(BaseModel):
    """Schema of a vehicle file (see the module docstring)."""

    model_config = ConfigDict(extra="forbid")
    key: str
    name: str
    description: str = ""
    sources: dict[str, str]
    dofs: list[int] | Literal["6dof", "horizontal", "yaw"]
    rigid_body: RigidBody
    mass_matrix: Number | None = None
    added_mass: Number | None = None
    damping: Damping
    restoring: Restoring
    thrusters: Thrusters

    @field_validator("dofs")
    @classmethod
    def _dofs(cls, v):
        return list(DOF_SETS[v]) if isinstance(v, str) else v


def _square6(x: Number | None, what: str) -> np.ndarray:
    if x is None:
        return np.zeros((6, 6))
    a = x.array()
    if a.shape == (6,):
        return np.diag(a)
    if a.shape == (6, 6):
        return a
    raise ValueError(f"{what}: expected 6 values (diagonal) or a 6×6 matrix, got shape {a.shape}")


def _vec(x: Number | None, n: int, what: str) -> np.ndarray:
    if x is None:
        return np.zeros(n)
    a = x.array()
    if a.shape != (n,):
        raise ValueError(f"{what}: expected {n} values, got shape {a.shape}")
    return a


def _provenance(obj: BaseModel, prefix: str = "") -> dict[str, dict]:
    out: dict[str, dict] = {}
    for name in type(obj).model_fields:
        val = getattr(obj, name)
        path = f"{prefix}{name}"
        if isinstance(val, Number):
            out[path] = {"tag": val.tag, "source": val.source, "note": val.note}
        elif isinstance(val, BaseModel):
            out.update(_provenance(val, path + "."))
    return out


def vehicle_from_dict(data: dict[str, Any], where: str = "vehicle") -> VehicleModel:
    """Build a `VehicleModel` from the parsed contents of a vehicle file."""
    try:
        f = VehicleFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(p) for p in err["loc"])
        raise ValueError(f"{where}: {loc}: {err['msg']}") from None
    for path, prov in _provenance(f).items():
        if prov["source"] not in f.sources:
            raise ValueError(f"{where}: {path}.source {prov['source']!r} is not one of the file's sources {sorted(f.sources)}")
    rb = f.rigid_body
    m = rb.mass.value
    r_g = _vec(rb.r_g, 3, f"{where}: rigid_body.r_g")
    if f.mass_matrix is not None:
        if f.added_mass is not None:
            raise ValueError(f"{where}: give either mass_matrix (total M) or added_mass, not both")
        M_RB = _square6(f.mass_matrix, f"{where}: mass_matrix")
        M_A = np.zeros((6, 6))
    else:
        if rb.inertia is None:
            raise ValueError(f"{where}: rigid_body.inertia is required unless mass_matrix is given")
        inertia = rb.inertia.array()
        if inertia.shape not in ((3,), (3, 3)):
            raise ValueError(f"{where}: rigid_body.inertia: expected 3 values or a 3×3 matrix, got shape {inertia.shape}")
        M_RB = rigid_body_mass(m, inertia, r_g)
        M_A = _square6(f.added_mass, f"{where}: added_mass")
    D_L = _square6(f.damping.linear, f"{where}: damping.linear")
    D_Q = _vec(f.damping.quadratic, 6, f"{where}: damping.quadratic")
    th = f.thrusters
    if th.kind == "matrix":
        if th.matrix is None:
            raise ValueError(f"{where}: thrusters.matrix is required for kind 'matrix'")
        B = th.matrix.array()
    elif th.kind == "geometry":
        if th.positions is None or th.directions is None:
            raise ValueError(f"{where}: thrusters.positions and thrusters.directions are required for kind 'geometry'")
        B = thruster_matrix(th.positions.array(), th.directions.array())
    else:
        B = np.eye(6)
    try:
        thrusters = ThrusterConfig(
            B, th.u_min.array(), th.u_max.array(), names=tuple(th.names or ()), generalized=th.kind == "generalized"
        )
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    return VehicleModel(
        name=f.name,
        key=f.key,
        description=f.description,
        dofs=tuple(f.dofs),
        M_RB=M_RB,
        M_A=M_A,
        D_L=D_L,
        D_Q=D_Q,
        W=f.restoring.weight.value,
        B=f.restoring.buoyancy.value,
        r_g=r_g,
        r_b=_vec(f.restoring.r_b, 3, f"{where}: restoring.r_b"),
        thrusters=thrusters,
        provenance={"sources": dict(f.sources), "items": _provenance(f)},
    )


def _library_dir():
    return resources.files(__name__)


def list_vehicles() -> list[str]:
    """Keys of the bundled vehicles."""
    return sorted(p.name[:-5] for p in _library_dir().iterdir() if p.name.endswith(".yaml"))


def load_vehicle(name: str) -> VehicleModel:
    """A bundled vehicle by key (e.g. ``"bluerov2_heavy"``) or a path to a vehicle YAML file."""
    path = Path(name)
    if path.suffix in (".yaml", ".yml") and path.exists():
        text, where = path.read_text(), str(path)
    else:
        res = _library_dir() / f"{name}.yaml"
        if res.is_file():
            text, where = res.read_text(), f"vehicle library {name}.yaml"
        else:
            from ...scenario.registry import PLUGIN_ERRORS, PLUGIN_VEHICLES  # vehicles of installed plug-ins

            if name not in PLUGIN_VEHICLES:
                why = PLUGIN_ERRORS.get(f"vehicle.{name}")
                if why:
                    raise ValueError(f"vehicle {name!r} is not available: {why}")
                raise ValueError(f"unknown vehicle {name!r}; bundled vehicles: {', '.join(list_vehicles())}")
            file, dist = PLUGIN_VEHICLES[name]
            text, where = Path(file).read_text(), f"vehicle {name!r} of plug-in {dist} ({file})"
    return _vehicle_from_text(text, where)


@functools.lru_cache(maxsize=64)
def _vehicle_from_text(text: str, where: str) -> VehicleModel:
    """Parsed once per file content: a VehicleModel is immutable (frozen, read-only arrays)."""
    data = yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    if not isinstance(data, dict):
        raise ValueError(f"{where}: a vehicle file must be a mapping")
    return vehicle_from_dict(data, where)
