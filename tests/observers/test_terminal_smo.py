"""Terminal sliding-mode observer of seed 001 eq. (50) (observers/terminal_smo.py) on systems with known answers.

Truths: the yaw double integrator ψ̈ = u + d (exact zero-order-hold solution) and a
damped 1-DOF yaw vehicle (fine RK4). Independent references: the observer written
literally in the paper's z-coordinates (eqs. 8, 9, 25, 50), the linear error matrix
A_o of eq. (11) with the note's eigenvalues, and the high-gain observer with the same
linear gains (which the terminal SMO must beat to a tolerance band, seed 001 §IV).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvftc.actuators import ThrusterConfig
from auvftc.controllers.pd import PDController
from auvftc.observers.high_gain import HighGainObserver
from auvftc.observers.terminal_smo import TerminalSlidingModeObserver
from auvftc.references import FigureEight
from auvftc.rotations import wrap_angle
from auvftc.sensors import Sensor, SensorSuite
from auvftc.actuators import Actuators
from auvftc.simulation import Timing, run_loop
from auvftc.vehicle import VehicleModel, load_vehicle

from _known_systems import check_batch_equals_singles, double_integrator, damped_yaw, pose, cmd, di_truth, damped_truth, M_Y, DL_Y, DQ_Y  # noqa: E402

T2, L1, L2, A, B, C = 1.0, 2.5, -0.222, 0.5, 2.5, 0.1  # the defaults (seed 001 §IV; roles as reconstructed)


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


def z_coordinate_reference(psi, u, h, T2=T2, L1=L1, L2=L2, a=A, b=B, c=C, delta=None):
    """The paper's form on the double integrator (F̂ = 0, Ĝ = 1), Euler, written literally:
    ż₁ᵉ = T₂z₁ᵉ + z₂ᵉ − L₁Δ₁ − b sig^a(Δ₁), ż₂ᵉ = −T₂²z₁ᵉ − T₂z₂ᵉ + u − L₂Δ₁ − c sgn(Δ₁), η̇ᵉ = z₂ᵉ + T₂z₁ᵉ
    (with a boundary layer δ: sgn(x) → sat(x/δ), sig^a(x) → δ^(a−1)x for |x| ≤ δ)."""
    z1, z2 = psi[0], -T2 * psi[0]  # η̂(0) = ψ(0), η̇̂(0) = 0
    out = [z2 + T2 * z1]
    for k in range(len(u)):
        d1 = z1 - psi[k]
        if delta is None or abs(d1) > delta:
            sig, sgn = abs(d1) ** a * np.sign(d1), np.sign(d1)
        else:
            sig, sgn = delta ** (a - 1) * d1, d1 / delta
        dz1 = T2 * z1 + z2 - L1 * d1 - b * sig
        dz2 = -T2 * T2 * z1 - T2 * z2 + u[k] - L2 * d1 - c * sgn
        z1, z2 = z1 + h * dz1, z2 + h * dz2
        out.append(z2 + T2 * z1)
    return np.array(out)


def settling_time(err, t, tol):
    """First time after which |err| stays ≤ tol."""
    bad = np.flatnonzero(np.abs(err) > tol)
    return 0.0 if bad.size == 0 else t[min(bad[-1] + 1, len(t) - 1)]


# ----------------------------------------------------------------------------------- gains


def test_default_gains_and_the_error_matrix_of_eq_11():
    obs = TerminalSlidingModeObserver(load_vehicle("odin"), 0.01)
    np.testing.assert_array_equal(obs.T2, np.eye(3))
    np.testing.assert_array_equal(obs.L1, 2.5 * np.eye(3))
    np.testing.assert_array_equal(obs.L2, -0.222 * np.eye(3))
    assert (obs.a, obs.b.tolist(), obs.c.tolist(), obs.boundary_layer) == (0.5, [2.5] * 3, [0.1] * 3, None)
    assert obs.disturbance_kind is None
    eig = np.linalg.eigvals(obs.error_matrix)
    #  [check]: A_o = [[T₂ − L₁, I], [−(T₂² + L₂), −T₂]] has eigenvalues −1.25 ± 0.846j
    np.testing.assert_allclose(np.sort(eig.real), -1.25, atol=1e-12)
    np.testing.assert_allclose(np.sort(np.abs(eig.imag)), math.sqrt(2.278 - 1.25**2), rtol=1e-12)
    np.testing.assert_allclose(np.abs(eig.imag), 0.846, atol=1e-3)


# ------------------------------------------------------------------- known-answer dynamics


def test_equals_the_papers_z_coordinate_form():
    h, N = 0.01, 500
    u = 0.8 * np.sin(1.3 * np.arange(N) * h)
    psi, r = di_truth(0.4, -0.6, u, 0.05, h)
    # continuous injections (boundary layer): equal to round-off
    obs = TerminalSlidingModeObserver(double_integrator(), h, boundary_layer=1e-3)
    _, er = run_observer(obs, psi, u, h)
    np.testing.assert_allclose(er, z_coordinate_reference(psi, u, h, delta=1e-3), atol=1e-11)
    # pure sign: round-off may flip sgn(Δ₁≈0), which moves η̇̂ by at most the chatter scale c·h
    _, er = run_observer(TerminalSlidingModeObserver(double_integrator(), h), psi, u, h)
    np.testing.assert_allclose(er, z_coordinate_reference(psi, u, h), atol=C * h)
    assert np.abs(er - r).max() > 0.5  # (the comparison spans the whole transient)


def test_linear_part_is_the_high_gain_observer_with_equivalent_gains():
    """b = c = 0: in original coordinates the observer is the HGO with L₁ and L₂ + T₂L₁ (ε = 1)."""
    h, N = 0.01, 400
    u = np.cos(0.9 * np.arange(N) * h)
    psi, r = damped_truth(0.1, 0.7, u, h, 4)
    veh = damped_yaw()
    _, e_t = run_observer(TerminalSlidingModeObserver(veh, h, T2=0.7, L1=2.0, L2=0.3, b=0.0, c=0.0), psi, u, h)
    _, e_h = run_observer(HighGainObserver(veh, h, L1=2.0, L2=0.3 + 0.7 * 2.0, eps_h=1.0), psi, u, h)
    np.testing.assert_allclose(e_t, e_h, atol=1e-12)


def test_reaches_the_tolerance_band_faster_than_the_high_gain_observer_with_equal_linear_gains():
    """Seed 001 §IV: the terminal SMO "has good performance in the early stage compared with the
    high-gain observer". The note gives no finite-time bound, so compare settling times into
    |η̇̂ − η̇| ≤ tol with the HGO whose error matrix equals A_o (the linear part alone)."""
    h, N = 2e-3, 3500
    u = 0.5 * np.sin(0.8 * np.arange(N) * h)
    psi, r = di_truth(0.0, 0.5, u, 0.0, h)
    t = np.arange(N + 1) * h
    di = double_integrator()
    tsmo = TerminalSlidingModeObserver(di, h, drift="none")  # F = 0, Ĝ = 1: the exact model
    hgo = HighGainObserver(di, h, L1=L1, L2=L2 + T2 * L1, eps_h=1.0, drift="none")
    eig_h = np.sort_complex(np.linalg.eigvals(hgo.error_matrix))
    np.testing.assert_allclose(eig_h, np.sort_complex(np.linalg.eigvals(tsmo.error_matrix)), atol=1e-12)
    _, e_t = run_observer(tsmo, psi, u, h)
    _, e_h = run_observer(hgo, psi, u, h)
    ts = {tol: settling_time(e_t - r, t, tol) for tol in (1e-2, 1e-3)}
    th = {tol: settling_time(e_h - r, t, tol) for tol in (1e-2, 1e-3)}
    for tol in ts:
        # the linear observer settles as its eigenvalues predict, |e| ≲ C exp(Re λ t), Re λ = −1.25
        assert th[tol] > math.log(0.5 / tol) / 1.25 - 1.0
    assert ts[1e-2] < 0.7 * th[1e-2]
    assert ts[1e-3] < 0.4 * th[1e-3]
    assert ts[1e-3] - ts[1e-2] < 0.2  # a finite-time transient: a 10× tighter band costs almost nothing
    # after settling the terminal SMO error is at the discretisation level (ZOH lag h·|u|/2 plus
    # the sign chatter c·h), far below the HGO's
    late = t >= 3.0
    assert np.abs(e_t - r)[late].max() < h * (0.5 * np.abs(u).max() + C)
    assert np.abs(e_h - r)[late].max() > 5 * np.abs(e_t - r)[late].max()


def test_rejects_a_constant_unknown_acceleration_below_the_sign_gain():
    """ψ̈ = d, |d| < c: the sign term absorbs d (the linear HGO keeps the bias −L₁ d/(L₂ + T₂L₁))."""
    h, N, d = 2e-3, 3000, 0.06
    psi, r = di_truth(0.0, 0.0, np.zeros(N), d, h)
    t = np.arange(N + 1) * h
    di = double_integrator()
    ep, er = run_observer(TerminalSlidingModeObserver(di, h, drift="none"), psi, np.zeros(N), h)
    _, erh = run_observer(HighGainObserver(di, h, L1=L1, L2=L2 + T2 * L1, eps_h=1.0, drift="none"), psi, np.zeros(N), h)
    late = t >= 5.0
    bias = -L1 * d / (L2 + T2 * L1)
    assert (erh - r)[late].mean() == pytest.approx(bias, rel=0.01)
    assert np.abs(er - r)[late].max() < 0.05 * abs(bias)
    assert np.abs(ep - psi)[late].max() < 1e-5


def test_velocity_estimate_converges_on_a_damped_vehicle_with_a_known_input():
    h, N = 0.01, 600
    u = 1.5 * np.sin(0.7 * np.arange(N) * h) + 0.5
    psi, r = damped_truth(0.2, -0.8, u, h, 20)
    ep, er = run_observer(TerminalSlidingModeObserver(damped_yaw(), h), psi, u, h)
    t = np.arange(N + 1) * h
    assert abs(er[0] - r[0]) == pytest.approx(0.8)
    late = t >= 3.0
    # the Euler/ZOH lag h·ψ̈ (as for the HGO) plus the sign term's chatter c·h
    acc_max = np.abs(np.diff(r) / h).max()
    assert np.abs(er - r)[late].max() < h * acc_max + C * h
    assert np.abs(ep - psi)[late].max() < 1e-3


def test_boundary_layer_is_linear_inside_and_removes_the_chatter():
    """Inside |Δ₁| ≤ δ: sgn → Δ₁/δ and sig^a → δ^(a−1)Δ₁, so the observer is the HGO with
    L₁ + bδ^(a−1) and L₂ + T₂L₁ + c/δ + T₂bδ^(a−1) (ε = 1)."""
    h, N, delta = 0.01, 500, 1.0
    u = np.sin(0.5 * np.arange(N) * h)
    psi, r = di_truth(0.0, 0.3, u, 0.0, h)
    di = double_integrator()
    ep, e_b = run_observer(TerminalSlidingModeObserver(di, h, boundary_layer=delta), psi, u, h)
    assert np.abs(ep - psi).max() < delta
    k1 = L1 + B * delta ** (A - 1)
    k2 = L2 + T2 * L1 + C / delta + T2 * B * delta ** (A - 1)
    _, e_h = run_observer(HighGainObserver(di, h, L1=k1, L2=k2, eps_h=1.0), psi, u, h)
    np.testing.assert_allclose(e_b, e_h, atol=1e-12)
    # a thin layer keeps the fast transient, but the steady error is smooth (no c·h sign flips)
    h, N = 2e-3, 3000
    u = np.zeros(N)
    psi, r = di_truth(0.0, 0.5, u, 0.0, h)
    t = np.arange(N + 1) * h
    _, e_s = run_observer(TerminalSlidingModeObserver(di, h, drift="none"), psi, u, h)
    _, e_l = run_observer(TerminalSlidingModeObserver(di, h, boundary_layer=1e-4, drift="none"), psi, u, h)
    flips = lambda e: np.count_nonzero(np.diff(np.sign(np.diff(e[-1000:]))))  # noqa: E731
    assert flips(e_s - r) > 100 and flips(e_l - r) == 0
    assert np.abs(e_l - r)[-1000:].max() < 1e-5
    assert settling_time(e_l - r, t, 1e-3) < 1.5 * settling_time(e_s - r, t, 1e-3)
    # a layer too thin for the explicit step is rejected
    with pytest.raises(ValueError, match="^boundary_layer:"):
        TerminalSlidingModeObserver(di, 0.01, boundary_layer=1e-6)


# --------------------------------------------------------------------------- contract


def test_first_update_at_t0_does_not_advance():
    odin = load_vehicle("odin")
    obs = TerminalSlidingModeObserver(odin, 0.01)
    y0 = np.array([0.05, 0.05, 0.0, 0.0, 0.0, 0.01])
    obs.reset(0.0, y0)
    for _ in range(2):
        e = obs.update(0.0, y0, np.full(4, 50.0))
        np.testing.assert_array_equal(e.eta, y0)
        np.testing.assert_array_equal(e.eta_dot, 0.0)
        np.testing.assert_array_equal(e.output_error, 0.0)
        assert e.disturbance is None
    assert set(obs.diagnostics) == {"v1", "v2"}
    e = obs.update(0.01, y0 + [0.01, 0, 0, 0, 0, 0], np.zeros(4))
    e = obs.update(0.02, y0 + [0.01, 0, 0, 0, 0, 0], np.zeros(4))
    np.testing.assert_allclose(obs.diagnostics["v2"], [-C, 0.0, 0.0])  # sgn(Δ₁) of the x error at t = 0.01


def test_a_wrapped_yaw_measurement_does_not_excite_the_observer():
    h, N = 0.01, 300
    di = double_integrator()
    # a boundary layer keeps the injections continuous, so the two runs agree to round-off
    obs_a, obs_b = (TerminalSlidingModeObserver(di, h, boundary_layer=1e-3) for _ in range(2))
    psi, r = di_truth(3.0, 1.2, np.zeros(N), 0.0, h)
    obs_a.reset(0.0, pose(psi[0]))
    obs_b.reset(0.0, pose(wrap_angle(psi[0])))
    for k in range(N + 1):
        ea = obs_a.update(k * h, pose(psi[k]), cmd(0.0))
        eb = obs_b.update(k * h, pose(wrap_angle(psi[k])), cmd(0.0))
        np.testing.assert_allclose(eb.eta_dot, ea.eta_dot, atol=1e-9)
        np.testing.assert_allclose(eb.output_error, ea.output_error, atol=1e-9)
        assert abs(wrap_angle(eb.eta[5] - ea.eta[5])) < 1e-9


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"T2": 0.0}, "T2"),
        ({"T2": [[1.0, 2.0, 0], [-2.0, 1.0, 0], [0, 0, 1.0]]}, "T2"),
        ({"L1": [1.0, 2.0]}, "L1"),
        ({"L2": "x"}, "L2"),
        ({"L1": 0.0, "L2": -2.0}, "L1, L2"),
        ({"a": 1.5}, "a"),
        ({"a": 0.0}, "a"),
        ({"b": -1.0}, "b"),
        ({"c": [0.1, 0.1]}, "c"),
        ({"boundary_layer": 0.0}, "boundary_layer"),
        ({"drift": "rnn"}, "drift"),
        ({"L1": 300.0}, "dt"),
    ],
)
def test_bad_parameters_raise_naming_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        TerminalSlidingModeObserver(load_vehicle("odin"), 0.01, **kwargs)


def test_inputs_are_not_mutated():
    odin = load_vehicle("odin")
    b = np.array([2.5, 2.5, 1.0])
    obs = TerminalSlidingModeObserver(odin, 0.01, b=b, boundary_layer=[0.01, 0.01, 0.02])
    b[:] = -1
    np.testing.assert_array_equal(obs.b, [2.5, 2.5, 1.0])
    y = np.array([0.1, -0.2, 0.0, 0.0, 0.0, 3.1])
    u = np.array([10.0, -5.0, 3.0, 1.0])
    y_c, u_c = y.copy(), u.copy()
    obs.reset(0.0, y)
    for k in range(3):
        e = obs.update(0.01 * k, y, u)
        e.eta[:] = 7.0
    np.testing.assert_array_equal(y, y_c)
    np.testing.assert_array_equal(u, u_c)
    assert np.all(np.abs(obs.update(0.03, y, u).eta - y) < 1)


def test_batch_of_three_equals_three_separate_runs():
    check_batch_equals_singles(lambda v: TerminalSlidingModeObserver(v, 0.01), seed=2, diag_keys=("v1",))


# ------------------------------------------------------------------------ closed loop


def test_closed_loop_odin_pd_with_observer_feedback_keeps_the_estimation_error_bounded():
    odin = load_vehicle("odin")
    dt = 0.01
    obs = TerminalSlidingModeObserver(odin, dt)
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
    lag = dt * np.abs(res.signals["eta_ddot"]).max(axis=0) + C * dt
    assert np.all(np.abs(err[res.t >= 5.0]).max(axis=0) < lag)
    assert np.abs(res.tracking_error()[res.t >= 10.0]).max() < 0.05
