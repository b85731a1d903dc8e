"""The nominal model every controller and observer uses is the current-free Fossen model.

The true plant is Fossen's relative-motion model (added mass on ν̇_r, tests/vehicle/
test_plant_fossen.py); the methods keep the model their papers write,
M̂_η η̈ + Ĉ_η η̇ + D̂_η η̇ + ĝ_η = J⁻ᵀ τ with no current. Both shared entry points —
`controllers.base.inverse_dynamics` (every model-based controller) and
`observers.base.nominal_acceleration` (every model-based observer) — are checked here,
for the nominal vehicle of every bundled scenario, against the body-frame model with
ν_c = 0 mapped to the inertial frame (η̈ = J ν̇ + J̇ ν), written out in this file.
"""

from __future__ import annotations

import numpy as np
import pytest

from auvftc import list_scenarios, load_scenario
from auvftc.controllers.base import inverse_dynamics
from auvftc.observers.base import nominal_acceleration
from auvftc.rotations import jacobian, jacobian_dot
from auvftc.scenario.build import build


def _current_free_eta_ddot(v, eta, nu, tau_body):
    nu_dot = v.M_inv @ (tau_body - v.coriolis(nu) - v.damping(nu) @ nu - v.restoring(eta))
    return v.select(jacobian(eta) @ nu_dot + jacobian_dot(eta, nu) @ nu)


@pytest.fixture(scope="module")
def nominal_vehicles():
    out = {}
    for name in sorted(list_scenarios()):
        built = build(load_scenario(name))
        out.setdefault(built.nominal.key or built.nominal.name, (name, built.nominal))
    return out


def test_every_bundled_nominal_model_is_current_free(nominal_vehicles):
    rng = np.random.default_rng(11)
    assert len(nominal_vehicles) >= 5
    for key, (scenario, v) in nominal_vehicles.items():
        for _ in range(5):
            eta = v.mask(np.concatenate([rng.normal(size=3), rng.uniform(-0.6, 0.6, 3)]))
            nu = v.mask(rng.normal(size=6) * 0.3)
            eta_dot = v.kinematics(eta, nu)
            u = rng.uniform(-0.5, 0.5, v.m) * np.minimum(np.abs(v.thrusters.u_max), 1e3)
            expected = _current_free_eta_ddot(v, eta, nu, v.thrusters.B @ u)
            got = nominal_acceleration(v, eta, eta_dot, u)
            np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9 * (1 + np.abs(expected).max()), err_msg=f"{scenario}: {key}")
            # inverse dynamics: the body force that realises a desired η̈ on the same model
            eta_ddot = rng.normal(size=v.n)
            tau_s = inverse_dynamics(v, eta, eta_dot, eta_ddot)
            back = _current_free_eta_ddot(v, eta, nu, v.embed(tau_s))
            np.testing.assert_allclose(back, eta_ddot, rtol=1e-8, atol=1e-8, err_msg=f"{scenario}: {key}")
