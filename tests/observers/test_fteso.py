"""Adaptive finite-time ESO of seed 004 (observers.fteso), on systems with known answers.

Truths: a yaw double integrator ψ̈ = u + d(t) and a damped 1-DOF yaw vehicle
m ṙ + d_l r + d_q |r| r = u + m d(t), both integrated here with RK4 substeps under the
zero-order-held input, and the 6-DOF seed-004 torpedo with the note's 1.4× true plant.
The lumped disturbance the observer must recover is then H = d(t) (known) or, for the
torpedo, η̈_true − nominal_acceleration (observers.base definition).
"""

from __future__ import annotations


import numpy as np
import pytest

from auvftc.actuators import ThrusterConfig
from auvftc.controllers.pd import PDController
from auvftc.observers.base import nominal_acceleration
from auvftc.controllers.sliding.switching import sig
from auvftc.observers.fteso import TABLE1_A, AdaptiveFiniteTimeESO, adaptive_gains, gain_conditions
from auvftc.references import Sinusoid
from auvftc.rotations import body_to_inertial, jacobian, jacobian_dot
from auvftc.sensors import Sensor, SensorSuite
from auvftc.actuators import Actuators
from auvftc.simulation import Timing, run_loop
from auvftc.vehicle import VehicleModel, load_vehicle
from auvftc.vehicle.uncertainty import lumped


def yaw_vehicle(mass=1.0, d_lin=0.0, d_quad=0.0):
    D_L = np.zeros((6, 6))
    D_L[5, 5] = d_lin
    D_Q = np.zeros(6)
    D_Q[5] = d_quad
    M = np.eye(6)
    M[5, 5] = mass
    return VehicleModel(
        name="di", dofs=(5,), M_RB=M, M_A=np.zeros((6, 6)), D_L=D_L, D_Q=D_Q, W=0, B=0,
        r_g=np.zeros(3), r_b=np.zeros(3), thrusters=ThrusterConfig(np.eye(6), -1e3, 1e3),
    )


DI = yaw_vehicle()


def simulate_yaw(obs, h, T, u_fn, d_fn, mass=1.0, d_lin=0.0, d_quad=0.0, psi0=0.0, r0=0.0, sub=4, pose_only=False,
                 y_hook=None):
    """Truth ψ̈ = (u − d_l r − d_q|r|r)/m + d(t) by RK4 (sub steps per period), u held; feed the observer.

    Returns t (K,), truth r (K,), truth d (K,), estimates (list of Estimate), diagnostics (list of dict).
    """
    x = np.array([psi0, r0], dtype=float)

    def f(t, x, u):
        return np.array([x[1], (u - d_lin * x[1] - d_quad * abs(x[1]) * x[1]) / mass + d_fn(t)])

    def meas(t, x):
        y = np.zeros(6 if pose_only else 12)
        y[5] = x[0]
        if not pose_only:
            y[11] = x[1]
        return y if y_hook is None else y_hook(t, y)

    K = int(round(T / h))
    ts, rs, ds, ests, diags = [], [], [], [], []
    obs.reset(0.0, meas(0.0, x))
    u_vec = np.zeros(6)
    est = obs.update(0.0, meas(0.0, x), u_vec)
    for k in range(K + 1):
        t = k * h
        if k > 0:
            est = obs.update(t, meas(t, x), u_vec)
        ts.append(t), rs.append(x[1]), ds.append(d_fn(t)), ests.append(est), diags.append(obs.diagnostics)
        u = float(u_fn(t))
        u_vec = np.zeros(6)
        u_vec[5] = u
        hs = h / sub
        for j in range(sub):
            tj = t + j * hs
            k1 = f(tj, x, u)
            k2 = f(tj + hs / 2, x + hs / 2 * k1, u)
            k3 = f(tj + hs / 2, x + hs / 2 * k2, u)
            k4 = f(tj + hs, x + hs * k3, u)
            x = x + hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.array(ts), np.array(rs), np.array(ds), ests, diags


def settle_time(t, err, tol):
    """First time after which |err| stays ≤ tol (inf if it never settles)."""
    bad = np.flatnonzero(np.abs(err) > tol)
    if bad.size == 0:
        return t[0]
    return t[bad[-1] + 1] if bad[-1] + 1 < t.size else np.inf


# ----------------------------------------------------------- paper's algebra (§3.1, §3.2)
def test_table1_satisfies_gain_conditions_28():
    """Note §3.1: with Table 1, (a) 1.5057 > 0, (b) C3 = C1C2, (c) 2.38 > 1.2, (d) 1.2 > 1.152."""
    m = gain_conditions(0.7, 1.0, 1.2, 1.2, 3.0)
    assert m["a"] == pytest.approx(1.5057, abs=5e-5)
    assert m["b"] == pytest.approx(0.0, abs=1e-15)
    assert m["c"] == pytest.approx(2.38 - 1.2)
    assert m["d"] == pytest.approx(1.2 - 1.152)
    # the note calls (d) a thin margin: C4 = 2.8 already violates it, and the constructor says so
    assert gain_conditions(0.7, 1.0, 1.2, 1.2, 2.8)["d"] < 0
    with pytest.raises(ValueError, match=r"^C4: condition \(28d\)"):
        AdaptiveFiniteTimeESO(DI, 0.01, C4=2.8)


def test_adaptive_gains_printed_and_proof_scalings():
    """Eq. (27) as printed, and the note's G12 scaling for which the proof's eq. (32) holds."""
    R = np.array([1.0, 4.0])
    r = adaptive_gains(R, 1.0, 1.2, 1.2, 3.0, "printed")
    np.testing.assert_allclose(np.stack(r), [[1, 4], [1.2, 4.8], [1.2, 4.8], [3, 24], [3, 48]])
    r = adaptive_gains(R, 1.0, 1.2, 1.2, 3.0, "proof")
    np.testing.assert_allclose(np.stack(r), [[1, 4], [1.2, 4.8], [1.2, 19.2], [1.2, 19.2], [3, 48]])
    # proof scaling ⇔ (32): with ξ1 = R sig^β1(e), ξ2 = R e,
    # ρ3 sig^β2(e) + ½ρ4 sig^β1(e) + ρ5 e = C3 R|e|^(β1−1) ξ1 + ½ C3 R ξ1 + C4 R ξ2
    b1, e, Rs = 0.7, np.array([-0.3, 1e-3, 2.0]), 3.0
    r1, r2, r3, r4, r5 = adaptive_gains(Rs, 1.0, 1.2, 1.2, 3.0, "proof")
    lhs = r3 * sig(e, 2 * b1 - 1) + 0.5 * r4 * sig(e, b1) + r5 * e
    xi1, xi2 = Rs * sig(e, b1), Rs * e
    rhs = 1.2 * Rs * np.abs(e) ** (b1 - 1) * xi1 + 0.5 * 1.2 * Rs * xi1 + 3.0 * Rs * xi2
    np.testing.assert_allclose(lhs, rhs, rtol=1e-12)


def test_sig_at_zero_is_finite_and_regularisation_is_continuous():
    x = np.array([0.0, -0.0, 1e-300, -1e-300, 1e-12, 2.0, -3.0, 1e300])
    with np.errstate(all="raise"):
        for beta in (0.7, 0.4):
            s = sig(x, beta)
            assert np.all(np.isfinite(s))
            assert s[0] == 0.0 and s[1] == 0.0
            np.testing.assert_allclose(np.abs(s), np.abs(x) ** beta)
            np.testing.assert_array_equal(np.sign(s), np.sign(x))
            np.testing.assert_allclose(sig(-x, beta), -s)
    # regularised: linear inside |x| < δ, continuous at δ, finite slope δ^(β−1) at 0
    d, b = 1e-3, 0.4
    np.testing.assert_allclose(sig(np.array([d * (1 - 1e-12), d]), b, d), [d**b, d**b], rtol=1e-9)
    np.testing.assert_allclose(sig(1e-6, b, d) / 1e-6, d ** (b - 1))
    # the observer started with e1 = 0 exactly (note G13) stays finite and never warns
    obs = AdaptiveFiniteTimeESO(DI, 0.01)
    with np.errstate(all="raise"):
        _, _, _, ests, diags = simulate_yaw(obs, 0.01, 1.0, lambda t: 0.0, lambda t: 0.0)
    assert diags[0]["e1_norm"] == 0.0
    assert all(np.all(np.isfinite(e.disturbance)) and np.all(np.isfinite(e.eta_dot)) for e in ests)


@pytest.mark.parametrize("scaling", ["printed", "proof"])
def test_two_steps_are_eqs_25_to_27_by_hand(scaling):
    """Double integrator at rest, u = 0; the second sample reports velocity v (pose unchanged), so
    e1(h) = −v exactly, and the next Euler step of (25)–(27) is, with R = R0 (‖e1(0)‖ = 0 < ε0):
    ẑ2(2h) = −h φ2(−v) = h(ρ3 sig^β2(v) + ½ρ4 sig^β1(v) + ρ5 v),
    ẑ1(2h) = ẑ1(h) + h(A v − φ1(−v)),  R(2h) = R0 + h k."""
    h, R0, A, v = 0.1, 2.0, 0.05, 0.3
    obs = AdaptiveFiniteTimeESO(DI, h, A=A, R0=R0, gain_scaling=scaling)
    y = np.zeros(12)
    obs.reset(0.0, y)
    obs.update(0.0, y, np.zeros(6))
    y1 = y.copy()
    y1[11] = v
    e = obs.update(h, y1, np.zeros(6))
    assert e.output_error[0] == pytest.approx(-v) and e.disturbance[0] == 0.0
    z1_h = obs.diagnostics["z1_hat"][0]
    assert z1_h == 0.0
    e = obs.update(2 * h, y1, np.zeros(6))
    r1, r2, r3, r4, r5 = adaptive_gains(R0, 1.0, 1.2, 1.2, 3.0, scaling)
    b1, b2 = 0.7, 0.4
    assert e.disturbance[0] == pytest.approx(h * (r3 * v**b2 + 0.5 * r4 * v**b1 + r5 * v), rel=1e-12)
    assert obs.diagnostics["z1_hat"][0] == pytest.approx(z1_h + h * (A * v + r1 * v**b1 + r2 * v), rel=1e-12)
    assert obs.diagnostics["R"] == pytest.approx(R0 + h * 0.09, rel=1e-12)
    assert e.eta_dot[5] == pytest.approx(obs.diagnostics["z1_hat"][0])  # η̇̂ = ẑ1 − A x1, x1 = 0


# ------------------------------------------------------------- convergence, known answers
@pytest.mark.parametrize("scaling", ["printed", "proof"])
def test_double_integrator_constant_disturbance(scaling):
    """ψ̈ = u + 0.5 with a known u: ẑ2 → 0.5 and η̇̂ → ψ̇."""
    h = 0.01
    obs = AdaptiveFiniteTimeESO(DI, h, gain_scaling=scaling)
    t, r, d, ests, _ = simulate_yaw(obs, h, 10.0, lambda t: np.sin(0.5 * t), lambda t: 0.5, r0=0.3)
    dh = np.array([e.disturbance[0] for e in ests])
    vh = np.array([e.eta_dot[5] for e in ests])
    assert np.all([e.disturbance.shape == (1,) and e.eta_dot.shape == (6,) for e in ests[:2]])
    assert settle_time(t, dh - d, 2e-3) < 3.0
    # residual: Euler's A·h·ψ̈/2 bias of the z1 = x2 + A x1 coordinate (A = 0.05, ψ̈ ≤ 1.5), ≈ 4e-4
    assert np.abs(dh - d)[t > 5].max() < 1e-3
    assert np.abs(vh - r)[t > 3].max() < 1e-4
    np.testing.assert_allclose([e.output_error[0] for e in ests], vh - r, atol=1e-12)  # e1 = η̇̂ − x2


@pytest.mark.parametrize("scaling", ["printed", "proof"])
def test_double_integrator_slowly_varying_disturbance(scaling):
    """d(t) = 0.3 + 0.2 sin(0.2 t) varying inside each period (RK4 truth): ẑ2 tracks it closely."""
    h = 0.01
    obs = AdaptiveFiniteTimeESO(DI, h, gain_scaling=scaling)
    dfn = lambda t: 0.3 + 0.2 * np.sin(0.2 * t)  # noqa: E731
    t, r, d, ests, _ = simulate_yaw(obs, h, 20.0, lambda t: np.cos(0.3 * t), dfn)
    err = np.array([e.disturbance[0] for e in ests]) - d
    # a linear ESO with these gains lags a ramp by ḋ·ρ2/ρ5 ≈ 0.04·1.2/3 = 0.016; the FTESO is far closer
    assert np.abs(err)[t > 5].max() < 3e-3
    assert np.abs(np.array([e.eta_dot[5] for e in ests]) - r)[t > 5].max() < 1e-4


def test_damped_vehicle_disturbance_and_velocity():
    """m ṙ + d_l r + d_q|r|r = u + m·0.4 (nominal = the same vehicle), H = 0.4 exactly."""
    m, dl, dq = 2.0, 1.0, 0.5
    veh = yaw_vehicle(m, dl, dq)
    h = 0.005
    obs = AdaptiveFiniteTimeESO(veh, h)
    t, r, d, ests, _ = simulate_yaw(obs, h, 12.0, lambda t: 0.5 + 2 * np.sin(0.7 * t), lambda t: 0.4,
                                    mass=m, d_lin=dl, d_quad=dq, r0=-0.2)
    dh = np.array([e.disturbance[0] for e in ests])
    assert np.abs(r).max() > 0.5  # the damping terms matter
    assert settle_time(t, dh - 0.4, 2e-3) < 4.0
    assert np.abs(dh - 0.4)[t > 6].max() < 2e-3
    assert np.abs(np.array([e.eta_dot[5] for e in ests]) - r)[t > 4].max() < 1e-4


def test_torpedo_6dof_recovers_lumped_uncertainty():
    """Seed-004 vehicle, true plant 1.4× nominal (note R6), body disturbance of §2.3, measured [η, ν].

    H = η̈_true − nominal_acceleration(η, η̇, u) (observers.base); ẑ2 must track it on all 6 DOFs.
    """
    nom = load_vehicle("torpedo_70kg")
    plant = lumped(nom, 0.4)
    h, T = 0.01, 8.0
    obs = AdaptiveFiniteTimeESO(nom, h, R0=8.0)  # bandwidth ~ 14 rad/s: the roll mode oscillates at ~6 rad/s

    def tau_d(t):
        return np.array([4 + 3 * np.sin(0.3 * t), 5 * np.sin(0.2 * t), 2 + 4 * np.sin(0.1 * t),
                         3 + 2 * np.cos(0.1 * t), 4 * np.cos(0.2 * t), 4 + np.cos(0.3 * t)])

    def u_fn(t):
        return np.array([60 + 30 * np.sin(0.5 * t), 20 * np.sin(0.4 * t), 15 * np.cos(0.3 * t),
                         0.3 * np.sin(0.5 * t), 0.5 * np.sin(0.6 * t), 3 * np.sin(0.3 * t)])

    def acc(t, eta, nu, u):
        return plant.acceleration(eta, nu, u + tau_d(t))

    eta, nu = np.array([126.0, 0.0, 35.0, 0.0, 0.0, 0.0]), np.array([0.2, 0.0, 0.0, 0.0, 0.0, 0.0])
    obs.reset(0.0, np.concatenate([eta, nu]))
    u = np.zeros(6)
    errs, Hs = [], []
    K = int(round(T / h))
    for k in range(K + 1):
        t = k * h
        est = obs.update(t, np.concatenate([eta, nu]), u)
        u = u_fn(t)
        nd = acc(t, eta, nu, u)
        eta_ddot = jacobian(eta) @ nd + jacobian_dot(eta, nu) @ nu
        H = eta_ddot - nominal_acceleration(nom, eta, body_to_inertial(eta, nu), u)
        errs.append(est.disturbance - H), Hs.append(H)
        for _ in range(1):  # RK4 at the observer period
            hs = h
            k1e, k1n = body_to_inertial(eta, nu), acc(t, eta, nu, u)
            k2e, k2n = body_to_inertial(eta + hs / 2 * k1e, nu + hs / 2 * k1n), acc(t + hs / 2, eta + hs / 2 * k1e, nu + hs / 2 * k1n, u)
            k3e, k3n = body_to_inertial(eta + hs / 2 * k2e, nu + hs / 2 * k2n), acc(t + hs / 2, eta + hs / 2 * k2e, nu + hs / 2 * k2n, u)
            k4e, k4n = body_to_inertial(eta + hs * k3e, nu + hs * k3n), acc(t + hs, eta + hs * k3e, nu + hs * k3n, u)
            eta = eta + hs / 6 * (k1e + 2 * k2e + 2 * k3e + k4e)
            nu = nu + hs / 6 * (k1n + 2 * k2n + 2 * k3n + k4n)
            t += hs
    errs, Hs = np.array(errs), np.array(Hs)
    tt = np.arange(K + 1) * h
    late = tt > 5.0
    scale = np.abs(Hs[late]).max(axis=0)
    assert np.all(scale > 0.05)  # every DOF has a non-trivial lumped term
    assert np.all(np.abs(errs[late]).max(axis=0) < 0.05 * scale), np.abs(errs[late]).max(axis=0) / scale


# --------------------------------------------------------------- finite time, adaptive gain
def linear_eso(h, T, u_fn, d_fn, rho2, rho5):
    """The same ESO with the fractional terms removed (φ1 = ρ2 e1, φ2 = ρ5 e1), same Euler step, exact truth."""
    z1 = z2 = x2 = e1 = 0.0
    t = np.arange(int(round(T / h)) + 1) * h
    errs = [0.0 - d_fn(0.0)]
    for k in range(1, t.size):
        tp = t[k - 1]
        z1, z2 = z1 + h * (u_fn(tp) - rho2 * e1 + z2), z2 - h * rho5 * e1
        x2 = x2 + h * (u_fn(tp) + d_fn(tp))  # constant d: exact
        e1 = z1 - x2
        errs.append(z2 - d_fn(t[k]))
    return t, np.array(errs)


@pytest.mark.parametrize("scaling", ["printed", "proof"])
def test_reaches_tolerance_band_faster_than_linear_eso(scaling):
    """The note's T0 bound (54) is not computable (Ã1 is garbled, §3.2), so: with R frozen (k → 0), the
    FTESO reaches every band |e2| ≤ tol·|D| sooner than the linear ESO with equal linear gains ρ2, ρ5, and
    shrinks the band from 1e-1 to 1e-3 in a fraction of the linear ESO's ln(100)/ζω time."""
    h, T, D = 0.005, 12.0, 0.5
    u_fn = lambda t: np.sin(0.5 * t)  # noqa: E731
    obs = AdaptiveFiniteTimeESO(DI, h, gain_scaling=scaling, k=1e-12)
    t, _, d, ests, diags = simulate_yaw(obs, h, T, u_fn, lambda t: D, sub=1)
    assert diags[-1]["R"] == pytest.approx(1.0, abs=1e-9)
    e_ft = np.array([e.disturbance[0] for e in ests]) - d
    tl, e_lin = linear_eso(h, T, u_fn, lambda t: D, rho2=1.2, rho5=3.0)
    ts_ft = [settle_time(t, e_ft, tol * D) for tol in (1e-1, 1e-2, 1e-3)]
    ts_lin = [settle_time(tl, e_lin, tol * D) for tol in (1e-1, 1e-2, 1e-3)]
    assert np.all(np.isfinite(ts_ft)) and np.all(np.isfinite(ts_lin))
    for a, b in zip(ts_ft, ts_lin):
        assert a < 0.5 * b, (ts_ft, ts_lin)
    assert ts_ft[2] - ts_ft[0] < 0.25 * (ts_lin[2] - ts_lin[0]), (ts_ft, ts_lin)


def test_adaptive_gain_law_27():
    """Ṙ = k while ‖e1‖ ≥ ε0, 0 otherwise; R non-decreasing; R_max caps it."""
    h, k, eps0 = 0.01, 0.09, 1e-5
    # (i) exact model, no disturbance, coasting at constant speed: e1 = 0 up to round-off, which the
    # Euler step of sig^β1 amplifies to a limit cycle of order (h ρ1)^(1/(1−β1)) = 2e-7, below ε0: R stays at R0
    obs = AdaptiveFiniteTimeESO(DI, h, k=k, eps0=eps0, R0=1.0)
    _, _, _, _, diags = simulate_yaw(obs, h, 2.0, lambda t: 0.0, lambda t: 0.0, r0=0.4)
    en = np.array([dg["e1_norm"] for dg in diags])
    assert 1e-8 < en.max() < 10 * (h * 1.0) ** (1 / (1 - 0.7)) < eps0
    assert all(dg["R"] == 1.0 for dg in diags)
    # with the optional linearisation sig_delta above that amplitude there is no limit cycle at all
    obs = AdaptiveFiniteTimeESO(DI, h, k=k, eps0=eps0, R0=1.0, sig_delta=1e-4)
    _, _, _, _, diags = simulate_yaw(obs, h, 2.0, lambda t: 0.0, lambda t: 0.0, r0=0.4)
    assert max(dg["e1_norm"] for dg in diags) < 1e-13
    # (ii) a disturbance step at t = 1 s: R grows by exactly h·k per step while the previous ‖e1‖ ≥ ε0
    obs = AdaptiveFiniteTimeESO(DI, h, k=k, eps0=eps0, R0=1.0)
    t, _, _, _, diags = simulate_yaw(obs, h, 12.0, lambda t: 0.0, lambda t: 0.8 * (t >= 1.0), r0=0.4)
    R = np.array([dg["R"] for dg in diags])
    en = np.array([dg["e1_norm"] for dg in diags])
    dR = np.diff(R)
    np.testing.assert_allclose(dR, h * k * (en[:-1] >= eps0), atol=1e-15)
    assert np.all(dR >= 0)
    assert np.all(R[t <= 1.0] == 1.0)
    assert R[-1] > 1.0 + 10 * h * k  # it adapted while the error was outside its band ...
    assert np.all(R[t > 9] == R[-1])  # ... and stopped once ‖e1‖ < ε0 again
    assert np.all(en[t > 9] < eps0)
    # (iii) the optional cap
    obs = AdaptiveFiniteTimeESO(DI, h, k=50.0, R0=1.0, R_max=1.5)
    _, _, _, _, diags = simulate_yaw(obs, h, 2.0, lambda t: 0.0, lambda t: 0.8 * (t >= 0.5))
    assert max(dg["R"] for dg in diags) == 1.5


# ------------------------------------------------------------------ contract and discrete time
def test_update_at_zero_elapsed_time_does_not_advance():
    obs = AdaptiveFiniteTimeESO(DI, 0.01)
    y0 = np.zeros(12)
    y0[5], y0[11] = 0.3, 0.1
    obs.reset(0.0, y0)
    before = obs.diagnostics
    e0 = obs.update(0.0, y0, np.full(6, 50.0))
    e0b = obs.update(0.0, y0, np.full(6, -50.0))
    for key, val in obs.diagnostics.items():
        np.testing.assert_array_equal(val, before[key])
    assert e0.disturbance[0] == 0.0 and e0.eta_dot[5] == pytest.approx(0.1) and e0.output_error[0] == 0.0
    np.testing.assert_array_equal(e0.eta_dot, e0b.eta_dot)
    with pytest.raises(ValueError, match=r"^t: "):
        obs.update(-0.01, y0, np.zeros(6))


def test_yaw_wrap_does_not_excite_the_observer():
    h = 0.01

    def jump(t, y):  # measured ψ jumps by ±2π half-way and back again
        y = y.copy()
        if 2.0 <= t < 3.0:
            y[5] -= 2 * np.pi
        elif t >= 3.0:
            y[5] += 2 * np.pi
        return y

    args = (h, 5.0, lambda t: np.sin(t), lambda t: 0.2)
    _, _, _, a, _ = simulate_yaw(AdaptiveFiniteTimeESO(DI, h), *args)
    _, _, _, b, _ = simulate_yaw(AdaptiveFiniteTimeESO(DI, h), *args, y_hook=jump)
    for ea, eb in zip(a, b):
        np.testing.assert_allclose(eb.disturbance, ea.disturbance, atol=1e-9)
        np.testing.assert_allclose(eb.eta_dot, ea.eta_dot, atol=1e-9)


def test_pose_only_measurement_needs_difference_mode():
    obs = AdaptiveFiniteTimeESO(DI, 0.01)
    with pytest.raises(ValueError, match=r"^y: velocity='measured'"):
        obs.reset(0.0, np.zeros(6))
    # "difference" mode: backward-differenced pose; converges on the double integrator from rest
    h = 0.01
    obs = AdaptiveFiniteTimeESO(DI, h, velocity="difference")
    t, r, d, ests, _ = simulate_yaw(obs, h, 10.0, lambda t: np.sin(0.5 * t), lambda t: 0.5, pose_only=True)
    dh = np.array([e.disturbance[0] for e in ests])
    assert np.abs(dh - d)[t > 5].max() < 5e-3
    # the backward difference is the velocity at t − h/2: error ≈ h/2·|ψ̈| ≤ 0.005·1.5
    assert np.abs(np.array([e.eta_dot[5] for e in ests]) - r)[t > 5].max() < 0.6 * h * 1.5


def test_batch_of_three_equals_three_runs_and_inputs_not_mutated():
    veh = load_vehicle("odin")
    h = 0.02
    rng = np.random.default_rng(4)
    Y = rng.normal(size=(3, 12)) * np.array([1, 1, 0, 0, 0, 1] * 2)  # inactive channels zero
    U = rng.normal(size=(3, 4)) * 30
    seq = [(Y + 0.05 * i * np.array([1, -1, 0, 0, 0, 0.5] * 2), U * np.cos(0.3 * i)) for i in range(30)]
    A = [0.1, 0.2, 0.3]
    A_in = np.array(A)

    def run(sl):
        obs = AdaptiveFiniteTimeESO(veh, h, A=A_in)
        obs.reset(0.0, seq[0][0][sl])
        out = []
        for i, (y, u) in enumerate(seq):
            y_in, u_in = y[sl].copy(), u[sl].copy()
            e = obs.update(i * h, y_in, u_in)
            np.testing.assert_array_equal(y_in, y[sl])
            np.testing.assert_array_equal(u_in, u[sl])
            out.append((e.disturbance, e.eta_dot, obs.diagnostics["R"]))
        return out

    batch = run(slice(None))
    assert batch[-1][0].shape == (3, 3) and batch[-1][1].shape == (3, 6) and batch[-1][2].shape == (3,)
    for j in range(3):
        single = run(j)
        for (db, vb, Rb), (ds, vs, Rs) in zip(batch, single):
            np.testing.assert_allclose(db[j], ds, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(vb[j], vs, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(Rb[j], Rs, rtol=1e-12)
    np.testing.assert_array_equal(A_in, A)
    # per-run gains (batch dims on the gains) broadcast against the state batch
    obs = AdaptiveFiniteTimeESO(veh, h, A=np.array([[0.1, 0.2, 0.3]] * 3), R0=np.array([1.0, 2.0, 3.0]))
    obs.reset(0.0, Y)
    assert obs.update(h, Y, U).disturbance.shape == (3, 3)
    np.testing.assert_array_equal(obs.diagnostics["R"], [1.0, 2.0, 3.0])


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"A": -0.1}, "A"),
        ({"A": [0.1, 0.2]}, "A"),
        ({"C1": 0.0}, "C1"),
        ({"C2": np.nan}, "C2"),
        ({"C3": 2.0}, "C3"),  # (28b) C3 = C1·C2
        ({"beta1": 0.6}, "beta1"),
        ({"beta1": 1.0}, "beta1"),
        ({"k": 0.0}, "k"),
        ({"eps0": -1e-5}, "eps0"),
        ({"R0": 0.0}, "R0"),
        ({"R_max": 0.5}, "R_max"),
        ({"sig_delta": -1.0}, "sig_delta"),
        ({"gain_scaling": "bandwidth"}, "gain_scaling"),
        ({"velocity": "estimated"}, "velocity"),
        ({"dt": 0.0}, "dt"),
    ],
)
def test_bad_parameters_raise_naming_the_parameter(kw, name):
    kw = {"dt": 0.01, **kw}
    with pytest.raises(ValueError, match=rf"^{name}: "):
        AdaptiveFiniteTimeESO(load_vehicle("odin"), **kw)


def test_defaults_are_table1_and_conditions_can_be_waived():
    obs = AdaptiveFiniteTimeESO(load_vehicle("odin"), 0.01)
    np.testing.assert_allclose(obs.A, [TABLE1_A[0], TABLE1_A[1], TABLE1_A[5]])  # x, y, ψ of 0.1 diag(...)
    assert (float(obs.C1), float(obs.C2), float(obs.C3), float(obs.C4)) == (1.0, 1.2, 1.2, 3.0)
    assert float(obs.beta2) == pytest.approx(0.4)
    assert obs.disturbance_kind == "lumped_acceleration"
    AdaptiveFiniteTimeESO(DI, 0.01, C3=2.0, check_conditions=False)


# ------------------------------------------------------------------------ closed loop
def test_closed_loop_smoke_odin_pd_observer_feedback():
    """run_loop(feedback="observer") with pose sensors, 1.4× true plant, PD on the estimates. The loop
    passes only η, so velocity="difference". Estimation errors stay small against the logged truth."""
    veh = load_vehicle("odin")
    plant = lumped(veh, 0.4)
    dt = 0.05
    obs = AdaptiveFiniteTimeESO(veh, dt, velocity="difference")
    ctrl = PDController(veh, dt, kp=[60, 60, 20], kd=[150, 150, 25])
    ref = Sinusoid(amplitude=[1.0, 0.5, 0, 0, 0, 0.5], omega=[0.3, 0.3, 0, 0, 0, 0.2])
    res = run_loop(
        plant=plant, nominal=veh, controller=ctrl, reference=ref, actuators=Actuators(plant.thrusters),
        timing=Timing(30.0, dt, 2), eta0=np.zeros(6), nu0=np.zeros(6), feedback="observer", observer=obs,
        sensors=SensorSuite([Sensor("position"), Sensor("attitude")]),
    )
    assert res.status == "ok"
    d = list(veh.dofs)
    v_true = res.signals["eta_dot"][:, d]
    v_err = res.estimates["eta_dot"][:, d] - v_true
    H = res.signals["lumped_acceleration"]
    H_err = res.estimates["disturbance"] - H
    assert np.all(np.isfinite(v_err)) and np.all(np.isfinite(H_err))
    assert np.all(np.abs(v_err).max(axis=0) < 0.1 * np.abs(v_true).max(axis=0))
    late = res.t > 10
    assert np.all(np.abs(H[late]).max(axis=0) > 0.01)
    assert np.all(np.abs(H_err[late]).max(axis=0) < 0.3 * np.abs(H[late]).max(axis=0))
    assert np.abs(res.tracking_error()).max() < 1.5


def test_closed_loop_measured_velocity_mode_through_run_loop():
    """velocity="measured" declares measures="state": run_loop passes [η_m, ν_m] (pose, DVL, gyro) and the
    controller gets the measured state plus ẑ2. The disturbance estimate tracks the logged truth H.
    At this coarse period the Euler step of sig^β chatters (≈ 0.006 m/s² in ẑ2 after 20 s, growing with
    R); the optional linearisation sig_delta = 3e-3 removes it (errors then ≈ 0.0015)."""
    veh = load_vehicle("odin")
    plant = lumped(veh, 0.4)
    dt = 0.05
    obs = AdaptiveFiniteTimeESO(veh, dt, sig_delta=3e-3)
    assert obs.measures == "state" and AdaptiveFiniteTimeESO(veh, dt, velocity="difference").measures == "pose"
    ctrl = PDController(veh, dt, kp=[60, 60, 20], kd=[150, 150, 25])
    ref = Sinusoid(amplitude=[1.0, 0.5, 0, 0, 0, 0.5], omega=[0.3, 0.3, 0, 0, 0, 0.2])
    res = run_loop(
        plant=plant, nominal=veh, controller=ctrl, reference=ref, actuators=Actuators(plant.thrusters),
        timing=Timing(20.0, dt, 2), eta0=np.zeros(6), nu0=np.zeros(6), feedback="observer", observer=obs,
        sensors=SensorSuite([Sensor("position"), Sensor("attitude"), Sensor("dvl"), Sensor("gyro")]),
    )
    assert res.status == "ok"
    d = list(veh.dofs)
    v_true = res.signals["eta_dot"][:, d]
    H = res.signals["lumped_acceleration"]
    late = res.t > 5
    np.testing.assert_allclose(res.estimates["eta_dot"][late][:, d], v_true[late], atol=2e-3 * np.abs(v_true).max())
    assert np.all(np.abs((res.estimates["disturbance"] - H)[late]).max(axis=0) < 0.1 * np.abs(H[late]).max(axis=0))

