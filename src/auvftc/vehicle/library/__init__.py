"""Named vehicles: one YAML file per vehicle in this folder, each citing its sources.

Every numeric item in a vehicle file is ``{value, tag, source, note}`` where `tag`
says what the number is: ``published`` (in a paper or data set named by `source`),
``derived`` (computed from published facts; `note` gives the formula),
``reconstructed`` (a documented reconstruction, `source` names the note) or
``placeholder`` (invented so the model can run). The tags are kept on the loaded
`VehicleModel` as `provenance`, so reports can say which numbers are not published.

A vehicle file is read like a scenario file (safe YAML, size and depth limits,
duplicate keys rejected) and every error names the file, line and key; numbers must
be finite, matrices rectangular, the mass positive.
"""

from __future__ import annotations

import functools
import math
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, ValidationError, field_validator

from ...actuators import ThrusterConfig, thruster_matrix
from ...scenario.yamlio import ScenarioError, line_of, load_yaml_with_lines
from ..model import DOF_SETS, VehicleModel, rigid_body_mass

__all__ = ["load_vehicle", "list_vehicles", "vehicle_from_dict", "VehicleFile"]

Tag = Literal["published", "derived", "reconstructed", "placeholder"]


class Number(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    value: float | list[float] | list[list[float]]
    tag: Tag
    source: str
    note: str = ""

    @field_validator("value", mode="before")
    @classmethod
    def _numbers(cls, v):
        """A finite number, a list of them, or a rectangular matrix (list of equal-length lists)."""
        def number(x, where):
            if isinstance(x, bool) or not isinstance(x, (int, float)):
                raise ValueError(f"{where}must be a number, got {x!r}")
            if not math.isfinite(x):
                raise ValueError(f"{where}must be finite, got {x}")

        if not isinstance(v, list):
            number(v, "")
        elif v and all(isinstance(row, list) for row in v):
            if len({len(row) for row in v}) > 1:
                raise ValueError(f"rows of different lengths {[len(row) for row in v]}: a matrix must be rectangular")
            for i, row in enumerate(v):
                for j, x in enumerate(row):
                    number(x, f"entry [{i}][{j}] ")
        else:
            for i, x in enumerate(v):
                number(x, f"entry [{i}] ")
        return v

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


def _square6(x: Number | None, fail, path: tuple) -> np.ndarray:
    if x is None:
        return np.zeros((6, 6))
    a = x.array()
    if a.shape == (6,):
        return np.diag(a)
    if a.shape == (6, 6):
        return a
    raise fail(f"expected 6 values (diagonal) or a 6×6 matrix, got shape {a.shape}", path + ("value",))


def _vec(x: Number | None, n: int, fail, path: tuple) -> np.ndarray:
    if x is None:
        return np.zeros(n)
    a = x.array()
    if a.shape != (n,):
        raise fail(f"expected {n} values, got shape {a.shape}", path + ("value",))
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


def vehicle_from_dict(data: dict[str, Any], where: str = "vehicle", lines: dict | None = None) -> VehicleModel:
    """Build a `VehicleModel` from the parsed contents of a vehicle file.

    Errors are `ScenarioError` (a ValueError) naming `where` (the file), the line (from
    `lines`, the key lines of `scenario.yamlio.load_yaml_with_lines`) and the key.
    """
    lines = lines or {}

    def fail(msg: str, path: tuple = ()) -> ScenarioError:
        return ScenarioError(msg, file=where, path=tuple(path), line=line_of(lines, tuple(path)))

    try:
        f = VehicleFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and ("[" in p or p.startswith("function-"))))
        msg = {"extra_forbidden": "unknown key", "missing": "missing required key"}.get(err["type"], err["msg"]).removeprefix("Value error, ")
        if err["type"] not in ("extra_forbidden", "missing") and "input" in err and not isinstance(err["input"], (dict, list)) and "got " not in msg:
            msg += f" (got {err['input']!r})"
        raise fail(msg, loc) from None
    for path, prov in _provenance(f).items():
        if prov["source"] not in f.sources:
            raise fail(f"{prov['source']!r} is not one of the file's sources {sorted(f.sources)}", tuple(path.split(".")) + ("source",))
    rb = f.rigid_body
    m = rb.mass.value
    if not isinstance(m, float) or not m > 0:
        raise fail(f"the mass must be one positive number (kg), got {m}", ("rigid_body", "mass", "value"))
    r_g = _vec(rb.r_g, 3, fail, ("rigid_body", "r_g"))
    if f.mass_matrix is not None:
        if f.added_mass is not None:
            raise fail("give either mass_matrix (total M) or added_mass, not both", ("added_mass",))
        M_RB = _square6(f.mass_matrix, fail, ("mass_matrix",))
        M_A = np.zeros((6, 6))
    else:
        if rb.inertia is None:
            raise fail("rigid_body.inertia is required unless mass_matrix is given", ("rigid_body",))
        inertia = rb.inertia.array()
        if inertia.shape not in ((3,), (3, 3)):
            raise fail(f"expected 3 values or a 3×3 matrix, got shape {inertia.shape}", ("rigid_body", "inertia", "value"))
        M_RB = rigid_body_mass(m, inertia, r_g)
        M_A = _square6(f.added_mass, fail, ("added_mass",))
    D_L = _square6(f.damping.linear, fail, ("damping", "linear"))
    D_Q = _vec(f.damping.quadratic, 6, fail, ("damping", "quadratic"))
    th = f.thrusters
    if th.kind == "matrix":
        if th.matrix is None:
            raise fail("thrusters.matrix is required for kind 'matrix'", ("thrusters", "kind"))
        B = th.matrix.array()
        if B.ndim != 2 or B.shape[0] != 6:
            raise fail(f"expected a 6×m matrix (one column per thruster), got shape {B.shape}", ("thrusters", "matrix", "value"))
    elif th.kind == "geometry":
        if th.positions is None or th.directions is None:
            raise fail("thrusters.positions and thrusters.directions are required for kind 'geometry'", ("thrusters", "kind"))
        try:
            B = thruster_matrix(th.positions.array(), th.directions.array())
        except ValueError as exc:
            raise fail(str(exc).splitlines()[0], ("thrusters", "positions")) from None
    else:
        B = np.eye(6)
    try:
        thrusters = ThrusterConfig(
            B, th.u_min.array(), th.u_max.array(), names=tuple(th.names or ()), generalized=th.kind == "generalized"
        )
    except ValueError as exc:
        raise fail(str(exc).splitlines()[0], ("thrusters",)) from None
    try:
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
            r_b=_vec(f.restoring.r_b, 3, fail, ("restoring", "r_b")),
            thrusters=thrusters,
            provenance={"sources": dict(f.sources), "items": _provenance(f)},
        )
    except ValueError as exc:
        text = str(exc).splitlines()[0].removeprefix(f"{f.key}: ").removeprefix("vehicle: ")
        raise fail(text) from None


def _library_dir():
    return resources.files(__name__)


def list_vehicles() -> list[str]:
    """Keys of the bundled vehicles."""
    return sorted(p.name[:-5] for p in _library_dir().iterdir() if p.name.endswith(".yaml"))


def load_vehicle(name: str) -> VehicleModel:
    """A bundled vehicle by key (e.g. ``"bluerov2_heavy"``) or a path to a vehicle YAML file.

    Raises `ScenarioError` (a ValueError) naming the file, line and key of what is wrong.
    """
    path = Path(name)
    if path.suffix in (".yaml", ".yml") or "/" in str(name):
        if not path.exists():
            raise ScenarioError("no such vehicle file", file=str(path))
        if not path.is_file():
            raise ScenarioError("not a file (a vehicle file is one YAML file)", file=str(path))
        try:
            text = path.read_text()
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError(f"cannot read the vehicle file: {exc}", file=str(path)) from None
        where = str(path)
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
    data, lines = load_yaml_with_lines(text, where)
    if not isinstance(data, dict):
        raise ScenarioError("a vehicle file must be a mapping of keys to values", file=where, line=1)
    return vehicle_from_dict(data, where, lines)
