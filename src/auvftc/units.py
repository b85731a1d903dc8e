"""Units and names of what a run produces: logged series (netCDF attributes) and metrics (tables).

Series
------
`series_metadata(name, width, ...)` gives the CF attributes of one logged series of a
`Result` (``units``, ``long_name`` and, where the CF standard-name table has one,
``standard_name``) and the name of its last dimension:

* ``dof`` (6: x, y, z, phi, theta, psi) — generalised coordinates; the linear DOFs are in
  m (m/s, m/s², N) and the angular ones in rad (rad/s, rad/s², N m);
* ``dof_active`` — the same names restricted to the vehicle's active DOFs;
* ``state`` (12: the pose η then the body velocity ν = u, v, w, p, q, r) — measurements;
* ``axis`` (3: north, east, down) — inertial vectors such as the current velocity;
* ``thruster`` — one entry per thruster (names from the vehicle file).

A generalised-coordinate series mixes metres and radians, which one CF ``units`` string
cannot express; such a series carries ``units`` as the list of per-entry units along its
last dimension, separated by commas (e.g. ``"m, m, m, rad, rad, rad"``), in the order of
that dimension's coordinate. A series whose units are not known (a controller's internal
state) has no ``units`` attribute and says so in ``comment``.

Metrics
-------
`metric_unit(key, degrees=False)` gives the unit of a metric key (``rms_psi``, ``itae_x``,
``energy``, ...) and the factor converting the stored SI value into that unit (angles in
rad, or in deg with ``degrees=True``).
"""

from __future__ import annotations

import math

__all__ = [
    "DOF_NAMES",
    "VELOCITY_NAMES",
    "STATE_NAMES",
    "AXIS_NAMES",
    "series_metadata",
    "metric_unit",
    "dof_units",
]

from .vehicle.model import DOF_NAMES

VELOCITY_NAMES = ("u", "v", "w", "p", "q", "r")
STATE_NAMES = DOF_NAMES + VELOCITY_NAMES
AXIS_NAMES = ("north", "east", "down")

# unit of a linear / angular entry for each physical quantity
_QUANTITY = {
    "pose": ("m", "rad"),
    "rate": ("m s-1", "rad s-1"),
    "acceleration": ("m s-2", "rad s-2"),
    "force": ("N", "N m"),
}

# name → (quantity or fixed unit, long name); quantities are per DOF, a leading "=" is a fixed unit
_CORE = {
    "eta": ("pose", "pose η = [x, y, z, φ, θ, ψ] (NED position of the body origin, zyx Euler angles)"),
    "nu": ("rate", "body-frame velocity ν = [u, v, w, p, q, r]"),
    "eta_ref": ("pose", "reference pose η_d"),
    "eta_dot_ref": ("rate", "reference pose rate η̇_d (earth frame)"),
    "tau": ("force", "generalised force τ = B u_applied delivered by the thrusters (body frame)"),
    "u_cmd": ("thrust", "thruster command from the controller"),
    "u_applied": ("thrust", "thruster force delivered to the plant (after saturation and faults)"),
}
_ESTIMATES = {
    "eta": ("pose", "observer estimate of the pose η̂"),
    "eta_dot": ("rate", "observer estimate of the pose rate η̇̂ (earth frame)"),
    "output_error": ("pose", "observer output error η̂ − η_measured"),
}
_SIGNALS = {
    "y": ("pose+rate", "measured state [η, ν] (sensor outputs with noise and sensor faults)"),
    "y_filtered": ("pose+rate", "measured state [η, ν] after the measurement filter"),
    "v_c": ("=m s-1", "ocean current velocity in the earth frame (NED)"),
    "tau_d": ("force", "external disturbance force and moment (body frame)"),
    "eta_dot": ("rate", "true pose rate η̇ = J(η)ν (earth frame)"),
    "eta_ddot": ("acceleration", "true pose acceleration η̈"),
    "lumped_acceleration": ("acceleration", "true lumped disturbance: η̈ not explained by the nominal model"),
    "drift": ("acceleration", "true drift F in η̈ = F + G(η) u"),
    "thruster_faults_active": ("=1", "activation flag of each thruster fault"),
    "sensor_faults_active": ("=1", "activation flag of each sensor fault"),
}
_DIAGNOSTICS = {
    "tau_desired": ("force", "generalised force the controller asks for, before allocation"),
}
_DISTURBANCE = {
    "lumped_acceleration": ("acceleration", "observer estimate of the lumped disturbance acceleration"),
    "drift": ("acceleration", "observer estimate of the drift F in η̈ = F + G(η) u"),
    "force": ("force", "observer estimate of the disturbance force"),
}


def dof_units(quantity: str, names) -> list[str]:
    """Per-entry units of a generalised-coordinate quantity ('pose', 'rate', 'acceleration', 'force')."""
    lin, ang = _QUANTITY[quantity]
    return [ang if n in ("phi", "theta", "psi", "p", "q", "r") else lin for n in names]


def _thrust_units(thruster_names, generalized: bool) -> list[str]:
    if generalized:  # one actuator per DOF: the moments are in N m
        return ["N m" if n in ("K", "M", "N") else "N" for n in thruster_names]
    return ["N"] * len(thruster_names)


def series_metadata(group: str, name: str, width: int | None, *, active_dofs, thruster_names,
                    generalized_thrusters: bool = False, disturbance_kind: str | None = None) -> tuple[str | None, dict]:
    """(name of the last dimension or None, CF attributes) of one logged series.

    `group` is ``"core"``, ``"est"``, ``"diag"`` or ``"sig"``; `width` the length of the
    series' last axis (None for a series with no channel axis); `active_dofs` the names of
    the active DOFs. Unknown series get a dimension from their width (``dof``, ``dof_active``,
    ``state``, ``thruster``) or None, and no ``units``.
    """
    table = {"core": _CORE, "est": _ESTIMATES, "sig": _SIGNALS, "diag": _DIAGNOSTICS}[group]
    entry = table.get(name)
    if group == "est" and name == "disturbance":
        entry = _DISTURBANCE.get(disturbance_kind or "", None)
    active = list(active_dofs)
    m = len(thruster_names)
    dim = None
    names: list[str] | None = None
    if width is not None:
        kind = entry[0] if entry else ""
        if kind == "thrust":
            dim = "thruster"
        elif name.endswith("_faults_active"):
            dim = name[: -len("s_active")]  # thruster_fault, sensor_fault
        elif name == "v_c" and width == 3:
            dim = "axis"
        elif width == 6:
            dim, names = "dof", list(DOF_NAMES)
        elif width == len(active) and width != 6:
            dim, names = "dof_active", active
        elif width == 12:
            dim, names = "state", list(STATE_NAMES)
        elif width == m:
            dim = "thruster"
    attrs: dict = {}
    if entry is None:
        label = {"est": "observer estimate", "diag": "controller or observer internal state",
                 "sig": "logged signal", "core": "series"}[group]
        attrs["long_name"] = f"{label} {name}"
        attrs["comment"] = "units depend on the component that logged it; see its documentation"
        return dim, attrs
    kind, long_name = entry
    attrs["long_name"] = long_name
    if kind.startswith("="):
        attrs["units"] = kind[1:]
    elif kind == "thrust":
        units = _thrust_units(thruster_names, generalized_thrusters)
        attrs["units"] = units[0] if len(set(units)) == 1 else ", ".join(units)
    elif kind == "pose+rate":
        attrs["units"] = ", ".join(dof_units("pose", DOF_NAMES) + dof_units("rate", VELOCITY_NAMES))
    elif names is not None:
        attrs["units"] = ", ".join(dof_units(kind, names))
    if name.endswith("faults_active"):
        attrs.update(flag_values=[0, 1], flag_meanings="inactive active")
    return dim, attrs


# metric family → (unit in terms of the channel unit "U", power of the channel unit)
_METRIC_FAMILIES = {
    "rms": ("{U}", 1, "RMS tracking error"),
    "mate": ("{U}", 1, "mean absolute tracking error"),
    "max_abs": ("{U}", 1, "largest absolute tracking error"),
    "iae": ("{U} s", 1, "∫|e| dt"),
    "ise": ("{U}² s", 2, "∫e² dt"),
    "itae": ("{U} s²", 1, "∫t|e| dt"),
    "itse": ("{U}² s²", 2, "∫t e² dt"),
    "settling": ("s", 0, "time after which |e| stays within tol"),
    "est_vel_rms": ("{U}/s", 1, "RMS velocity-estimation error"),
    "est_dist_rms": ("{U}/s²", 1, "RMS disturbance-estimation error (acceleration)"),
}
_ANGLE = ("phi", "theta", "psi")


def metric_unit(key: str, degrees: bool = False) -> tuple[str, float]:
    """(unit, factor) for a metric key: value_in_unit = factor × stored SI value.

    Per-DOF keys are ``<family>_<dof>`` (``rms_x``, ``itae_psi``, ``est_vel_rms_r``...); angle
    DOFs are rad, or deg with `degrees`. Unknown keys give ``("", 1.0)``.
    """
    fixed = {
        "settling_all": "s", "energy": "N² s", "chattering": "N/s", "est_vel_settling": "s",
        "est_vel_rms_early": "m/s, rad/s", "t_diverged": "s",
    }
    if key in fixed:
        return fixed[key], 1.0
    base, _, dof = key.rpartition("_")
    if base not in _METRIC_FAMILIES or dof not in DOF_NAMES:
        return "", 1.0
    pattern, power, _ = _METRIC_FAMILIES[base]
    if dof in _ANGLE:
        unit, factor = ("deg", math.degrees(1.0) ** power) if degrees else ("rad", 1.0)
    else:
        unit, factor = "m", 1.0
    return pattern.format(U=unit), factor
