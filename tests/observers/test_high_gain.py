"""High-gain observer of seed 001 eq. (48) (observers/high_gain.py) on systems with known answers.

Truths: the yaw double integrator ψ̈ = u + d (exact zero-order-hold solution) and a
damped 1-DOF yaw vehicle (fine RK4). On the double integrator with the exact model the
estimation error obeys the linear recursion e_{k+1} = (I + h A_e) e_k (+ the known
ZOH forcing), so its decay rate and its steady bias under a constant unknown
acceleration are known in closed form.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvftc.actuators import ThrusterConfig
from auvftc.controllers.pd import PDController
from auvftc.observers.high_gain import HighGainObserver
from auvftc.references import FigureEight
from auvftc.rotations import wrap_angle
from auvftc.sensors import Sensor, SensorSuite
from auvftc.actuators import Actuators
from auvftc.simulation import Timing, run_loop
from auvftc.vehicle import VehicleModel, load_vehicle

from _known_systems import check_batch_equals_singles, double_integrator, damped_yaw, pose, cmd, di_truth, damped_truth, M_Y, DL_Y, DQ_Y  # noqa: E402


def run_observer(obs, psi, u, h):
    """Drive obs as run_loop does; returns η̂ and η̇̂ of the yaw DOF at every sample."""
    N = len(u)
    est_psi, est_r = np.empty(N + 1), np.empty(N + 1)
    obs.reset(0.0, pose(psi[0]))
    e = obs.update(0.0, pose(psi[0]), cmd(0.0))
    est_psi[0], est_r[0] = e.eta[5], e.eta_dot[5]
    for k in range(1, N + 1):
        e = obs.update(k * h, pose(psi[k]), cmd(u[k - 1]))
        est_psi[k], est_r[k] = e.eta[5], e.eta_dot[5]
    return est_psi, est_r


# ----------------------------------------------------------------------------------- gains


def test_default_gains_are_the_papers_and_error_matrix_is_hurwitz():
    odin = load_vehicle("odin")  # (x, y, ψ)
    obs = HighGainObserver(odin, 0.01)
    np.testing.assert_array_equal(obs.L1, np.diag([2.0, 2.0, 10.0]))
    np.testing.assert_array_equal(obs.L2, np.diag([2.0, 2.0, 10.0]))
    assert obs.eps_h == 0.05
    A = obs.error_matrix
    assert A.shape == (6, 6)
    eig = np.sort_complex(np.linalg.eigvals(A))
    # per DOF: s² + (l₁/ε)s + l₂/ε² = 0
    expected = np.sort_complex(np.concatenate([np.roots([1, l / 0.05, l / 0.05**2]) for l in (2.0, 2.0, 10.0)]))
    np.testing.assert_allclose(eig, expected, rtol=1e-9)
    assert np.all(eig.real < 0)
    # angular DOFs take 10, translational 2 on other DOF sets too
    yaw = HighGainObserver(double_integrator(), 0.001)
    np.testing.assert_array_equal(yaw.L1, [[10.0]])


# ------------------------------------------------------------------- known-answer dynamics


def test_error_follows_the_linear_recursion_exactly_on_the_double_integrator():
    """u = 0: the truth is ψ = ψ0 + r0 t, and the observer error is exactly (I + h A_e)^k e0."""
    h, N = 0.01, 200
    obs = HighGainObserver(double_integrator(), h, L1=3.0, L2=4.0, eps_h=0.2)
    psi, r = di_truth(0.3, 0.7, np.zeros(N), 0.0, h)
    ep, er = run_observer(obs, psi, np.zeros(N), h)
    Phi = np.eye(2) + h * obs.error_matrix
    e = np.array([0.0, -0.7])
    for k in range(N + 1):
        np.testing.assert_allclose([ep[k] - psi[k], er[k] - r[k]], e, atol=1e-12)
        e = Phi @ e


def test_velocity_error_decays_at_the_rate_the_eigenvalues_predict():
    """Default yaw gains (l = 10, ε = 0.05): eigenvalues −22.54 and −177.46; after the fast mode
    has died the error decays like exp(λ_slow t). Exponential fit of log|e_v| over time."""
    h, N = 1e-3, 1000
    obs = HighGainObserver(double_integrator(), h)
    lam = np.linalg.eigvals(obs.error_matrix).real
    lam_slow = lam.max()
    assert lam_slow == pytest.approx(-100 + math.sqrt(100**2 - 4000), rel=1e-12)
    u = 0.4 * np.sin(2.0 * np.arange(N) * h)  # a known input; the model cancels it
    psi, r = di_truth(0.0, 10.0, u, 0.0, h)
    _, er = run_observer(obs, psi, u, h)
    t = np.arange(N + 1) * h
    win = (t >= 0.06) & (t <= 0.3)
    ev = np.abs(er - r)[win]
    slope = np.polyfit(t[win], np.log(ev), 1)[0]
    # continuous-time prediction within 2 %, the explicit-Euler one (ln|1 + hλ|/h) within 0.5 %
    assert slope == pytest.approx(lam_slow, rel=0.02)
    assert slope == pytest.approx(math.log(abs(1 + h * lam_slow)) / h, rel=0.005)
    # and the error then stays in the band set by the ZOH/Euler lag h·ψ̈/2
    assert np.abs(er - r)[t > 0.6].max() < 0.55 * h * 0.4


def test_constant_unknown_acceleration_gives_the_predicted_steady_bias():
    """ψ̈ = d unknown to the observer: steady e₁ = −d ε²/L₂ and e₂ = −L₁ ε d/L₂ + h d/2 (Euler)."""
    h, N, d = 1e-3, 4000, 0.3
    L1, L2, eps = 2.0, 3.0, 0.1
    obs = HighGainObserver(double_integrator(), h, L1=L1, L2=L2, eps_h=eps)
    psi, r = di_truth(0.0, 0.0, np.zeros(N), d, h)
    ep, er = run_observer(obs, psi, np.zeros(N), h)
    assert ep[-1] - psi[-1] == pytest.approx(-d * eps**2 / L2, rel=1e-6)
    assert er[-1] - r[-1] == pytest.approx(-L1 * eps * d / L2 + h * d / 2, rel=1e-6)
    # the continuous-time bias, to O(h)
    assert er[-1] - r[-1] == pytest.approx(-L1 * eps * d / L2, abs=h * d)


def test_velocity_estimate_converges_on_a_damped_vehicle_with_a_known_input():
    """Exact nominal model: after the transient the velocity error is the Euler/ZOH lag O(h ψ̈),
    so it is first order in h (10× smaller at h/10)."""
    veh = damped_yaw()
    late_err = {}
    for h, sub in ((0.01, 20), (0.001, 2)):
        N = int(round(6.0 / h))
        u = 1.5 * np.sin(0.7 * np.arange(N) * h) + 0.5
        psi, r = damped_truth(0.2, -0.8, u, h, sub)
        ep, er = run_observer(HighGainObserver(veh, h), psi, u, h)
        t = np.arange(N + 1) * h
        assert abs(er[0] - r[0]) == pytest.approx(0.8)
        late = t >= 1.0
        acc_max = np.abs(np.diff(r) / h).max()
        assert np.abs(er - r)[late].max() < h * acc_max
        assert np.abs(ep - psi)[late].max() < h * h * acc_max
        late_err[h] = np.abs(er - r)[late].max()
        if h == 0.01:
            # without the drift model the unmodelled damping leaves a clear bias
            _, er0 = run_observer(HighGainObserver(veh, h, drift="none"), psi, u, h)
            assert np.abs(er0 - r)[late].max() > 5 * late_err[h]
    assert 5 < late_err[0.01] / late_err[0.001] < 20


# --------------------------------------------------------------------------- contract


def test_first_update_at_t0_does_not_advance_and_reset_starts_at_the_measurement():
    odin = load_vehicle("odin")
    obs = HighGainObserver(odin, 0.01)
    y0 = np.array([0.05, 0.05, 0.0, 0.0, 0.0, 0.01])
    obs.reset(0.0, y0)
    for _ in range(2):
        e = obs.update(0.0, y0, np.full(4, 50.0))
        np.testing.assert_array_equal(e.eta, y0)
        np.testing.assert_array_equal(e.eta_dot, 0.0)
        np.testing.assert_array_equal(e.output_error, 0.0)
        assert e.disturbance is None and e.output_error.shape == (3,)
    assert obs.disturbance_kind is None
    assert set(obs.diagnostics) == {"injection_1", "injection_2"}
    with pytest.raises(ValueError, match="^t:"):
        obs.update(-0.01, y0, np.zeros(4))


def test_a_wrapped_yaw_measurement_does_not_excite_the_observer():
    h, N = 0.01, 300
    obs_a, obs_b = HighGainObserver(double_integrator(), h), HighGainObserver(double_integrator(), h)
    psi, r = di_truth(3.0, 1.2, np.zeros(N), 0.0, h)  # crosses π at t ≈ 0.12 s
    obs_a.reset(0.0, pose(psi[0]))
    obs_b.reset(0.0, pose(wrap_angle(psi[0])))
    for k in range(N + 1):
        ea = obs_a.update(k * h, pose(psi[k]), cmd(0.0))
        eb = obs_b.update(k * h, pose(wrap_angle(psi[k])), cmd(0.0))
        np.testing.assert_allclose(eb.eta_dot, ea.eta_dot, atol=1e-9)
        np.testing.assert_allclose(eb.output_error, ea.output_error, atol=1e-9)
        assert abs(wrap_angle(eb.eta[5] - ea.eta[5])) < 1e-9
        assert abs(eb.eta[5] - wrap_angle(psi[k])) < 1.0  # stays on the measurement's branch
    assert abs(ea.eta_dot[5] - 1.2) < 1e-6


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"L1": -1.0}, "L1"),
        ({"L2": [1.0, 2.0]}, "L2"),
        ({"L1": [[1.0, 0.0], [0.0, 1.0]]}, "L1"),
        ({"L1": float("nan")}, "L1"),
        ({"L1": [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]], "L2": [[1.0, 3.0, 0], [-3.0, -1.0, 0], [0, 0, 1.0]]}, "L1, L2"),
        ({"eps_h": 0.0}, "eps_h"),
        ({"eps_h": "x"}, "eps_h"),
        ({"drift": "rnn"}, "drift"),
    ],
)
def test_bad_parameters_raise_naming_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        HighGainObserver(load_vehicle("odin"), 0.01, **kwargs)


def test_bad_time_step_raises():
    with pytest.raises(ValueError, match="^dt:"):
        HighGainObserver(load_vehicle("odin"), 0.0)
    # explicit Euler of the default yaw gains (λ = −177.5) is unstable beyond dt ≈ 0.0113 s
    with pytest.raises(ValueError, match="^dt: the forward-Euler"):
        HighGainObserver(load_vehicle("odin"), 0.02)
    HighGainObserver(load_vehicle("odin"), 0.02, eps_h=0.2)


def test_inputs_are_not_mutated_and_gains_are_copied():
    odin = load_vehicle("odin")
    L1 = np.array([2.0, 2.0, 10.0])
    obs = HighGainObserver(odin, 0.01, L1=L1)
    L1[:] = -5.0
    np.testing.assert_array_equal(np.diagonal(obs.L1), [2.0, 2.0, 10.0])
    y = np.array([0.1, -0.2, 0.0, 0.0, 0.0, 3.1])
    u = np.array([10.0, -5.0, 3.0, 1.0])
    y_c, u_c = y.copy(), u.copy()
    obs.reset(0.0, y)
    obs.update(0.0, y, u)
    e = obs.update(0.01, y, u)
    e.eta[:] = 99.0
    e.eta_dot[:] = 99.0
    e2 = obs.update(0.02, y, u)
    np.testing.assert_array_equal(y, y_c)
    np.testing.assert_array_equal(u, u_c)
    assert np.all(np.abs(e2.eta_dot) < 10) and np.all(np.abs(e2.eta - y) < 1)


def test_batch_of_three_equals_three_separate_runs():
    check_batch_equals_singles(lambda v: HighGainObserver(v, 0.01), seed=1, diag_keys=())


def test_batched_gains_equal_separate_observers():
    h, N = 0.01, 100
    di = double_integrator()
    obs = HighGainObserver(di, h, L1=[[[1.0]], [[3.0]]], L2=[[[2.0]], [[5.0]]], eps_h=0.5)
    sep = [HighGainObserver(di, h, L1=1.0, L2=2.0, eps_h=0.5), HighGainObserver(di, h, L1=3.0, L2=5.0, eps_h=0.5)]
    psi, r = di_truth(0.0, 0.5, np.zeros(N), 0.0, h)
    obs.reset(0.0, pose(psi[0]))  # one measurement, two gain sets
    for s in sep:
        s.reset(0.0, pose(psi[0]))
    for k in range(N + 1):
        e = obs.update(k * h, pose(psi[k]), cmd(0.0))
        for i, s in enumerate(sep):
            np.testing.assert_allclose(e.eta_dot[i], s.update(k * h, pose(psi[k]), cmd(0.0)).eta_dot, atol=1e-12)


# ------------------------------------------------------------------------ closed loop


def test_closed_loop_odin_pd_with_observer_feedback_keeps_the_estimation_error_bounded():
    odin = load_vehicle("odin")
    dt = 0.01
    obs = HighGainObserver(odin, dt)
    ctrl = PDController(odin, dt, kp=[400.0, 400.0, 40.0], kd=[500.0, 500.0, 30.0], feedforward=True)
    eta0 = np.array([0.05, 0.05, 0.0, 0.0, 0.0, 0.01])
    res = run_loop(
        plant=odin, controller=ctrl, reference=FigureEight(y0=2.0), actuators=Actuators(odin.thrusters),
        timing=Timing(20.0, dt, 2), eta0=eta0, nu0=np.zeros(6), feedback="observer", observer=obs,
        sensors=SensorSuite([Sensor("position"), Sensor("attitude")]),
    )
    assert res.status == "ok"
    err = (res.estimates["eta_dot"] - res.signals["eta_dot"])[:, [0, 1, 5]]
    assert np.all(np.isfinite(err))
    # exact nominal model and noise-free pose: after the transient only the Euler/ZOH lag h·η̈/2 remains
    lag = dt * np.abs(res.signals["eta_ddot"]).max(axis=0)
    assert np.all(np.abs(err[res.t >= 1.0]).max(axis=0) < lag)
    assert np.abs(res.tracking_error()[res.t >= 10.0]).max() < 0.05


def test_lumped_estimate_replaces_the_model_drift():
    """With an unknown constant acceleration d, passing lumped = d removes the steady bias (001 eqs. 48–50)."""
    v = double_integrator()
    d, h = 0.3, 0.001
    results = {}
    for lumped in (None, np.array([d])):
        obs = HighGainObserver(v, h, eps_h=1.0)
        psi, r = 0.0, 0.0
        obs.reset(0.0, np.zeros(6))
        for k in range(1, 20001):
            r += h * d
            psi += h * r - 0.5 * h * h * d  # exact for constant acceleration
            est = obs.update(k * h, np.array([0, 0, 0, 0, 0, psi]), np.zeros(6), **({} if lumped is None else {"lumped": lumped}))
        results[lumped is None] = abs(est.eta_dot[5] - r)
    assert results[True] > 0.05  # without it: the linear observer's bias
    assert results[False] < 1e-3
