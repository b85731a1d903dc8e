"""Model uncertainty: the *true* plant as a perturbation of the nominal vehicle.

docs/concepts/data-flow.md: the plant is integrated with the true vehicle, while every
controller and observer receives only the nominal one. The functions here build
that true vehicle from the nominal `VehicleModel` with ``dataclasses.replace``
(so the result is re-validated: symmetric positive-definite mass, dissipative
damping) and mark it as perturbed: its ``key`` gets a ``~scaled``,
``~lumped`` or ``~randomized`` suffix, its ``name`` a bracketed summary, and its
``provenance`` an ``"uncertainty"`` record with the factors used.

Every term is scaled as ``true = (1 + delta) * nominal``:

* mass: M_RB and (unless given separately) M_A. The Coriolis–centripetal
  matrix is not a parameter of `VehicleModel`; it is computed from the mass
  matrices (`coriolis_from_mass`, Fossen 2021 eq. 3.46), which is linear in M.
  Scaling M by 1 + delta therefore scales C(nu) by exactly 1 + delta too.
* damping: D_L and D_Q, hence D(nu_r) = D_L + diag(D_Q |nu_r|).
* restoring: W and B together. g(eta) (Fossen eq. 4.6) is linear in (W, B)
  jointly, so g scales by exactly 1 + delta (and W - B with it; a neutrally
  buoyant vehicle stays neutral).

The studies' settings:

* [002] §2, §12, 30 % uncertainty on M, C, D and g (Eq. (3)):
  ``lumped(v, 0.3)`` (true = 1.3 x nominal). The note's other reading,
  nominal = 0.7 x true, is ``lumped(v, 1/0.7 - 1)``.
* [003] §2 (R8), "+10 %" on the hydrodynamic terms, restoring nominal:
  ``scaled(v, mass=0.1, damping=0.1)``, i.e. M = 1.1 M*, C = 1.1 C*,
  D = 1.1 D*, G = G*.
* [004] §2.2 (R6), Delta N = 0.4 (M dv + C v + D v + g):
  ``lumped(v, 0.4)``, i.e. M, C, D and g all x 1.4.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Mapping

import numpy as np

from .model import VehicleModel

__all__ = ["scaled", "lumped", "randomized", "RANDOM_GROUPS"]

#: Parameter groups that `randomized` can perturb.
RANDOM_GROUPS = ("mass", "added_mass", "damping", "restoring")

_MAX_ATTEMPTS = 100


def _fraction(name: str, value) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{name}: must be a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number, got {value!r}") from None
    if not math.isfinite(x) or x <= -1.0:
        raise ValueError(f"{name}: fractional perturbation must be finite and > -1 (true = (1 + {name}) * nominal), got {value!r}")
    return x


def _perturbed(vehicle: VehicleModel, tag: str, summary: str, record: dict, **changes) -> VehicleModel:
    base_key = vehicle.key or vehicle.name
    provenance = dict(vehicle.provenance)
    provenance["uncertainty"] = {"kind": tag, "nominal": base_key, **record}
    return dataclasses.replace(
        vehicle,
        key=f"{base_key}~{tag}",
        name=f"{vehicle.name} [{summary}]",
        provenance=provenance,
        **changes,
    )


def _pct(x: float) -> str:
    return f"{x * 100:+g}%"


def scaled(
    vehicle: VehicleModel,
    *,
    mass: float = 0.0,
    coriolis: float | None = None,
    damping: float = 0.0,
    restoring: float = 0.0,
    added_mass: float | None = None,
) -> VehicleModel:
    """True plant with per-term fractional perturbations: ``true = (1 + delta) * nominal``.

    Parameters
    ----------
    vehicle : VehicleModel
        The nominal vehicle.
    mass : float
        delta of the mass matrices M_RB and, unless `added_mass` is given, M_A.
        C(nu) follows (it is computed from them): ``scaled(v, mass=0.1)`` has
        M = 1.1 M and C(nu) = 1.1 C(nu) exactly.
    coriolis : float, optional
        Only a consistency statement, since C cannot be scaled independently of
        M: if given it must equal the (common) mass perturbation, else ValueError.
    damping : float
        delta of D_L and D_Q.
    restoring : float
        delta of W and B (so of g(eta)).
    added_mass : float, optional
        delta of M_A alone (C_A then scales with it and C_RB with `mass`).

    Every delta must be > -1.
    """
    d_m = _fraction("mass", mass)
    d_a = d_m if added_mass is None else _fraction("added_mass", added_mass)
    d_d = _fraction("damping", damping)
    d_r = _fraction("restoring", restoring)
    if coriolis is not None:
        d_c = _fraction("coriolis", coriolis)
        if not math.isclose(d_m, d_a, rel_tol=1e-12, abs_tol=1e-15):
            raise ValueError(
                "coriolis: C_RB scales with mass and C_A with added_mass (C is computed from them); "
                "with different mass and added_mass leave coriolis unset"
            )
        if not math.isclose(d_c, d_m, rel_tol=1e-12, abs_tol=1e-15):
            raise ValueError(
                f"coriolis: C(nu) is computed from the mass matrices and scales with them; "
                f"it must equal mass ({d_m!r}) or be omitted, got {coriolis!r}"
            )
    factors = {"M_RB": 1 + d_m, "M_A": 1 + d_a, "D": 1 + d_d, "g": 1 + d_r}
    changed = [f"{k} {_pct(f - 1)}" for k, f in factors.items() if f != 1]
    summary = "true plant: " + (", ".join(changed) or "nominal")
    return _perturbed(
        vehicle,
        "scaled",
        summary,
        {"factors": factors},
        M_RB=(1 + d_m) * vehicle.M_RB,
        M_A=(1 + d_a) * vehicle.M_A,
        D_L=(1 + d_d) * vehicle.D_L,
        D_Q=(1 + d_d) * vehicle.D_Q,
        W=(1 + d_r) * vehicle.W,
        B=(1 + d_r) * vehicle.B,
    )


def lumped(vehicle: VehicleModel, fraction: float = 0.4) -> VehicleModel:
    """[004] §2.2 lumped uncertainty Delta N = fraction x (M dv + C(v) v + D(v) v + g(eta)).

    With M~ = fraction M^, C~ = fraction C^, D~ = fraction D^, g~ = fraction g^
    ((8) and (10) of [004]) the true plant is M, C, D and g all scaled by
    1 + fraction: ``scaled(v, mass=f, damping=f, restoring=f)``. Default 0.4.
    """
    f = _fraction("fraction", fraction)
    v = scaled(vehicle, mass=f, damping=f, restoring=f)
    provenance = dict(v.provenance)
    provenance["uncertainty"] = {**provenance["uncertainty"], "kind": "lumped", "fraction": f}
    return dataclasses.replace(
        v,
        key=f"{vehicle.key or vehicle.name}~lumped",
        name=f"{vehicle.name} [true plant: M, C, D, g {_pct(f)}]",
        provenance=provenance,
    )


def randomized(vehicle: VehicleModel, rng, bounds: Mapping[str, float]) -> VehicleModel:
    """Seeded random true plant for Monte Carlo campaigns.

    Each group named in `bounds` is perturbed by factors 1 + delta with delta
    uniform in ``[-bound, +bound]``, drawn independently per diagonal entry:

    * ``mass``: delta_i (i = 0..5) per DOF; M_RB <- S M_RB S with
      S = diag(sqrt(1 + delta_i)). Diagonal entries are scaled by exactly
      1 + delta_i, off-diagonal (i, j) entries by sqrt((1 + delta_i)(1 + delta_j)),
      and the congruence keeps the matrix symmetric and positive definite.
      M_A gets the same S unless ``added_mass`` is given (then it gets its own
      draws). C(nu) follows the mass matrices.
    * ``added_mass``: independent per-DOF draws for M_A (same congruence form).
    * ``damping``: per-DOF draws for D_L (same congruence, which keeps
      D_L + D_L^T positive semi-definite) and independent ones for D_Q.
    * ``restoring``: one common factor on W and B (g scaled as a whole; the net
      buoyancy of a neutral vehicle stays zero).

    The random stream has a fixed layout (25 uniforms per attempt, whatever the
    groups), so two campaigns with the same seed and different bounds use the
    same underlying numbers. With a common S for M_RB and M_A the result is
    always valid; with independent ``added_mass`` draws and an indefinite M_A
    the total mass could lose definiteness: such draws are rejected and
    resampled (up to 100 attempts, so the distribution is the uniform one
    conditioned on validity), never clipped.

    Parameters
    ----------
    vehicle : VehicleModel
        Nominal vehicle.
    rng : numpy.random.Generator, int or SeedSequence
        Source of randomness (an int or SeedSequence seeds ``default_rng``).
    bounds : dict[str, float]
        Maximum fractional perturbation per group (keys from `RANDOM_GROUPS`),
        each in [0, 1).
    """
    if not isinstance(bounds, Mapping):
        raise ValueError(f"bounds: must be a mapping of group -> fraction, got {bounds!r}")
    b: dict[str, float] = {}
    for key, value in bounds.items():
        if key not in RANDOM_GROUPS:
            raise ValueError(f"bounds: unknown group {key!r} (known: {', '.join(RANDOM_GROUPS)})")
        if isinstance(value, bool):
            raise ValueError(f"bounds: {key} must be a number, got {value!r}")
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"bounds: {key} must be a number, got {value!r}") from None
        if not (math.isfinite(x) and 0.0 <= x < 1.0):
            raise ValueError(f"bounds: {key} must be in [0, 1), got {value!r}")
        b[key] = x
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    b_m, b_a, b_d, b_r = (b.get(k, 0.0) for k in RANDOM_GROUPS)
    last_error = None
    for attempt in range(_MAX_ATTEMPTS):
        z = gen.uniform(-1.0, 1.0, size=25)
        d_m = b_m * z[0:6]
        d_a = b_a * z[6:12] if "added_mass" in b else d_m
        d_l = b_d * z[12:18]
        d_q = b_d * z[18:24]
        d_r = b_r * z[24]
        s_m, s_a, s_l = np.sqrt(1 + d_m), np.sqrt(1 + d_a), np.sqrt(1 + d_l)
        record = {
            "bounds": dict(b),
            "attempts": attempt + 1,
            "factors": {
                "M_RB": (1 + d_m).tolist(),
                "M_A": (1 + d_a).tolist(),
                "D_L": (1 + d_l).tolist(),
                "D_Q": (1 + d_q).tolist(),
                "g": float(1 + d_r),
            },
        }
        summary = "random true plant: " + (", ".join(f"{k} ±{v * 100:g}%" for k, v in b.items()) or "nominal")
        try:
            return _perturbed(
                vehicle,
                "randomized",
                summary,
                record,
                M_RB=s_m[:, None] * vehicle.M_RB * s_m[None, :],
                M_A=s_a[:, None] * vehicle.M_A * s_a[None, :],
                D_L=s_l[:, None] * vehicle.D_L * s_l[None, :],
                D_Q=(1 + d_q) * vehicle.D_Q,
                W=(1 + d_r) * vehicle.W,
                B=(1 + d_r) * vehicle.B,
            )
        except ValueError as exc:  # e.g. M_RB + M_A lost definiteness: resample
            last_error = exc
    raise ValueError(f"bounds: no valid perturbed vehicle in {_MAX_ATTEMPTS} draws (last error: {last_error})")
