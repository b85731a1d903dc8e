"""Sliding-mode observers of seeds 000 and 001 (observers/sliding_mode.py).

Known-answer systems: a yaw double integrator (η̈ = u) and a damped yaw vehicle, driven by known
inputs held over each control period, integrated exactly / with fine RK4 here, measured exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

from auvftc.actuators import ThrusterConfig
from auvftc.controllers.pd import PDController
from auvftc.observers.lmi import check_lmi
from auvftc.observers.sliding_mode import AdaptiveSlidingModeObserver, SlidingModeObserver
from auvftc.references import FigureEight
from auvftc.sensors import Sensor, SensorSuite
from auvftc.actuators import Actuators
from auvftc.simulation import Timing, run_loop
from auvftc.vehicle import load_vehicle
from auvftc.vehicle.model import VehicleModel

DI = VehicleModel(
    name="di", dofs=(5,), M_RB=np.eye(6), M_A=np.zeros((6, 6)), D_L=np.zeros((6, 6)), D_Q=np.zeros(6),
    W=0, B=0, r_g=np.zeros(3), r_b=np.zeros(3), thrusters=ThrusterConfig(np.eye(6), -1e3, 1e3),
)
I_Z, D_LIN, D_QUAD = 2.0, 0.8, 0.3
DAMPED = VehicleModel(
    name="damped yaw", dofs=(5,), M_RB=np.diag([1, 1, 1, 1, 1, I_Z]), M_A=np.zeros((6, 6)),
    D_L=np.diag([0, 0, 0, 0, 0, D_LIN]), D_Q=np.array([0, 0, 0, 0, 0, D_QUAD]),
    W=0, B=0, r_g=np.zeros(3), r_b=np.zeros(3), thrusters=ThrusterConfig(np.eye(6), -1e3, 1e3),
)


def luenberger(vehicle, dt, **kw):
    """The plain linear observer with the same linear gains: 001's observer without v₁, v₂."""
    return AdaptiveSlidingModeObserver(vehicle, dt, rho1=0.0, rho2=0.0, alpha_varpi=0.0, kappa_alpha=0.0, **kw)


def pose(psi):
    y = np.zeros(np.shape(psi) + (6,))
    y[..., 5] = psi
    return y


def cmd(u):
    out = np.zeros(np.shape(u) + (6,))
    out[..., 5] = u
    return out


def run_di(obs, *, d=0.0, dt=0.01, T=20.0, p0=0.3, v0=0.5, u_fn=np.sin, lumped=None):
    """Yaw double integrator ψ̈ = u + d, u held over each period (exact step); returns t, η̂̇ − ψ̇."""
    N = int(round(T / dt))
    p, v = np.asarray(p0, float), np.asarray(v0, float)
    obs.reset(0.0, pose(p))
    est = obs.update(0.0, pose(p), cmd(np.zeros_like(p)))
    errs = [est.eta_dot[..., 5] - v]
    for k in range(N):
        uk = u_fn(k * dt) + 0 * p
        a = uk + d
        p, v = p + dt * v + 0.5 * dt * dt * a, v + dt * a
        est = obs.update((k + 1) * dt, pose(p), cmd(uk), lumped)
        errs.append(est.eta_dot[..., 5] - v)
    return np.arange(N + 1) * dt, np.array(errs)


def entry_time(t, e, tol):
    """First time after which |e| stays ≤ tol (inf if it never settles)."""
    bad = np.flatnonzero(np.abs(e) > tol)
    if bad.size == 0:
        return 0.0
    return np.inf if bad[-1] == len(t) - 1 else t[bad[-1] + 1]


# ------------------------------------------------------------------ known answers
@pytest.mark.parametrize("make", [SlidingModeObserver, AdaptiveSlidingModeObserver, luenberger], ids=["smo000", "asmo001", "linear"])
def test_velocity_estimate_converges_on_double_integrator(make):
    dt = 0.005 if make is AdaptiveSlidingModeObserver else 0.01  # the sign terms chatter with h
    t, e = run_di(make(DI, dt), dt=dt, T=7.0)
    assert abs(e[0]) == pytest.approx(0.5)  # starts with η̂̇ = 0
    assert np.abs(e[t >= 5.0]).max() < 1e-2
    if make is SlidingModeObserver:
        # seed 000 §7: "the relative errors would reduce to zero quickly (about 3 seconds)"
        assert np.abs(e[t >= 3.0]).max() < 1e-2


@pytest.mark.parametrize("make", [SlidingModeObserver, luenberger], ids=["smo000", "linear"])
def test_residual_error_is_first_order_in_the_period(make):
    """Forward Euler of a convergent observer: the steady error scales with h."""
    res = []
    for dt in (0.02, 0.01, 0.005):
        t, e = run_di(make(DI, dt), dt=dt, T=4.0, v0=0.0)  # no initial error: only the Euler error
        res.append(np.abs(e[t >= 2.0]).max())
    r1, r2 = res[0] / res[1], res[1] / res[2]
    assert 1.6 < r1 < 2.4 and 1.6 < r2 < 2.4


def rk4_damped(psi, r, u, tau_d, h, sub=4):
    f = lambda r_: (u + tau_d - D_LIN * r_ - D_QUAD * abs(r_) * r_) / I_Z  # noqa: E731
    hs = h / sub
    for _ in range(sub):
        k1p, k1r = r, f(r)
        k2p, k2r = r + 0.5 * hs * k1r, f(r + 0.5 * hs * k1r)
        k3p, k3r = r + 0.5 * hs * k2r, f(r + 0.5 * hs * k2r)
        k4p, k4r = r + hs * k3r, f(r + hs * k3r)
        psi = psi + hs / 6 * (k1p + 2 * k2p + 2 * k3p + k4p)
        r = r + hs / 6 * (k1r + 2 * k2r + 2 * k3r + k4r)
    return psi, r


@pytest.mark.parametrize("make", [SlidingModeObserver, AdaptiveSlidingModeObserver], ids=["smo000", "asmo001"])
def test_damped_vehicle_nominal_model_and_lumped_estimate(make):
    """Damped yaw vehicle (RK4 truth): exact nominal model ⇒ convergence; with an unknown torque,
    passing the true drift F as ``lumped`` restores convergence (000 eq. 17b uses F̂)."""
    dt, T = (0.005 if make is AdaptiveSlidingModeObserver else 0.01), 8.0
    for tau_d, use_lumped in ((0.0, False), (0.6, True)):
        obs = make(DAMPED, dt)
        psi, r = 0.2, -0.4
        obs.reset(0.0, pose(psi))
        est = obs.update(0.0, pose(psi), cmd(0.0))
        errs = []
        for k in range(int(T / dt)):
            uk = 2.0 * np.sin(0.7 * k * dt) + 0.5
            rh = est.eta_dot[5]
            lumped = np.array([(tau_d - D_LIN * rh - D_QUAD * abs(rh) * rh) / I_Z]) if use_lumped else None
            psi, r = rk4_damped(psi, r, uk, tau_d, dt)
            est = obs.update((k + 1) * dt, pose(psi), cmd(uk), lumped)
            errs.append(est.eta_dot[5] - r)
        errs = np.array(errs)
        assert np.abs(errs[-int(3 / dt):]).max() < 1e-2, (tau_d, use_lumped)


@pytest.mark.parametrize(
    "make, T2, L1, L2",
    [
        (lambda dt: SlidingModeObserver(DI, dt, rho=0.0), 1.2, 3.7122, -2.0383),
        (lambda dt: luenberger(DI, dt), 1.0, 2.5, -0.222),
    ],
    ids=["smo000_rho0", "linear001"],
)
def test_linear_part_bias_under_unknown_constant_disturbance(make, T2, L1, L2):
    """Without the switching terms, an unknown constant acceleration d leaves the steady error
    A_o Δ = [0; d] (000 eq. 19 with F̂ − F = −d): velocity error Ξ = Δ₂ + T₂Δ₁ = −L₁ d / (T₂L₁ + L₂)."""
    d = 0.3
    t, e = run_di(make(0.01), d=d, dt=0.01, T=12.0, u_fn=lambda t: 0.0)
    expected = -L1 * d / (T2 * L1 + L2)
    np.testing.assert_allclose(e[t >= 10.0], expected, rtol=0.01)


def test_asmo_reaches_the_tolerance_band_faster_than_luenberger_under_unknown_disturbance():
    """Seed 001's claim (early-stage superiority, finite-time convergence): with an unknown
    constant disturbance the adaptive SMO enters and stays in a ±0.05 rad/s band well before the
    linear observer with the same L₁, L₂ (which settles to a bias of 1.10 d) or, when that bias
    exceeds the band, at all. One batch: d = 0.04, 0.3, −0.3."""
    dt, tol = 0.005, 0.05
    d = np.array([0.04, 0.3, -0.3])
    zeros = np.zeros(3)
    asmo = AdaptiveSlidingModeObserver(DI, dt)
    t, e_smo = run_di(asmo, d=d, dt=dt, T=12.0, p0=zeros + 0.3, v0=zeros + 0.5)
    _, e_lin = run_di(luenberger(DI, dt), d=d, dt=dt, T=12.0, p0=zeros + 0.3, v0=zeros + 0.5)
    t_smo = [entry_time(t, e_smo[:, i], tol) for i in range(3)]
    t_lin = [entry_time(t, e_lin[:, i], tol) for i in range(3)]
    assert max(t_smo) < 1.0
    assert 2.0 * t_smo[0] < t_lin[0] < np.inf  # bias 0.044 < tol: enters, but late
    assert t_lin[1] == t_lin[2] == np.inf  # bias 0.33 > tol: never
    np.testing.assert_allclose(np.abs(e_lin[-1, 1:]), 2.5 * 0.3 / (2.5 - 0.222), rtol=0.02)
    # the adaptive gain ϖ̂ grew, and stays bounded (it integrates |Δ₁|, which vanishes)
    w = asmo.diagnostics["varpi_hat"][:, 0]
    assert np.all((w > 0) & (w < 1.0))


# ------------------------------------------------------------------ the equations as written
def zeta_reference_000(T2, L1, L2, rho, P, ys, us, h):
    """Literal forward Euler of 000 eqs. (17)-(18), (27) in ζ coordinates (n = 1, F = 0, G = 1)."""
    Pb = np.linalg.inv(P)
    z1, z2 = ys[0], -T2 * ys[0]  # η̂(0) = y₀, η̂̇(0) = 0
    out = []
    for k in range(1, len(ys)):
        d1 = z1 - ys[k - 1]
        vs = -rho * np.linalg.norm(P, 2) * np.sign(d1)
        z1n = z1 + h * (T2 * z1 + z2 - L1 * d1 + Pb[0, 0] * vs)
        z2n = z2 + h * (-T2**2 * z1 - T2 * z2 + us[k - 1] - L2 * d1 + Pb[1, 0] * vs)
        z1, z2 = z1n, z2n
        out.append((z1, z2 + T2 * z1))
    return np.array(out)


def zeta_reference_001(T2, L1, L2, K1, rho2, alpha, kappa, th, ys, us, h):
    """Literal forward Euler of 001 eqs. (9)-(10), (25) in z coordinates (n = 1, 𝓕 = 0, G = 1)."""
    z1, z2, w = ys[0], -T2 * ys[0], 0.0
    out = []
    for k in range(1, len(ys)):
        d1 = z1 - ys[k - 1]
        v1 = K1 * abs(d1) ** th * np.sign(d1)
        v2 = rho2 * abs(d1) ** (2 * th - 1) * np.sign(d1) + (alpha + w) * np.sign(d1)
        z1n = z1 + h * (T2 * z1 + z2 - L1 * d1 - v1)
        z2n = z2 + h * (-T2**2 * z1 - T2 * z2 + us[k - 1] - L2 * d1 - v2)
        w = w + h * kappa * abs(d1)
        z1, z2 = z1n, z2n
        out.append((z1, z2 + T2 * z1))
    return np.array(out)


def test_implementation_equals_literal_euler_of_the_papers_equations():
    rng = np.random.default_rng(0)
    h, N = 0.01, 300
    ys = np.cumsum(rng.normal(0, 0.02, N + 1)) + 40.0  # a large offset: ζ₂ = η̇ − T₂η is large
    us = rng.normal(0, 1, N + 1)

    def drive(obs):
        obs.reset(0.0, pose(ys[0]))
        obs.update(0.0, pose(ys[0]), cmd(0.0))
        return np.array([[e.eta[5], e.eta_dot[5]] for e in (obs.update((k + 1) * h, pose(ys[k + 1]), cmd(us[k])) for k in range(N))])

    P = np.array([[0.9760, -0.6078], [-0.6078, 1.1705]])
    ref = zeta_reference_000(1.2, 3.7122, -2.0383, 0.2, P, ys, us, h)
    np.testing.assert_allclose(drive(SlidingModeObserver(DI, h)), ref, rtol=1e-9, atol=1e-9)
    ref = zeta_reference_001(1.0, 2.5, -0.222, 4.0, 50.0, 0.05, 20.5, 0.8, ys, us, h)
    np.testing.assert_allclose(drive(AdaptiveSlidingModeObserver(DI, h)), ref, rtol=1e-9, atol=1e-9)


def test_defaults_are_the_notes_values():
    odin = load_vehicle("odin")
    smo = SlidingModeObserver(odin, 0.01)
    np.testing.assert_allclose([smo.T2, smo.L1, smo.L2, smo.rho], [[1.2] * 3, [3.7122] * 3, [-2.0383] * 3, [0.2] * 3])
    np.testing.assert_allclose(smo.P[[0, 0, 3], [0, 3, 3]], [0.9760, -0.6078, 1.1705])
    # note 000 §4.6 [CHK]: ‖P‖ = 1.6888, ρ‖P‖ = 0.3378, P̄₁ = 1.5143 I, P̄₃ = 0.7863 I
    assert smo.P_norm == pytest.approx(1.6888, abs=1e-4)
    assert 0.2 * smo.P_norm == pytest.approx(0.3378, abs=1e-4)
    np.testing.assert_allclose(np.diag(smo._Pbar1), 1.5143, atol=1e-4)
    np.testing.assert_allclose(np.diag(smo._Pbar3), 0.7863, atol=1e-4)
    assert smo.lmi_max_eig < 0  # published gains satisfy (25) at the default σ = 0.5, ε_o = 1
    asmo = AdaptiveSlidingModeObserver(odin, 0.01)
    np.testing.assert_allclose([asmo.T2, asmo.L1, asmo.L2, asmo.rho2, asmo.kappa_alpha], [[1.0] * 3, [2.5] * 3, [-0.222] * 3, [50.0] * 3, [20.5] * 3])
    np.testing.assert_allclose([np.diag(asmo.P1), np.diag(asmo.P2)], [[1.1546] * 3, [1.4845] * 3])
    assert asmo.vartheta == 0.8 and asmo.sigma == 2.0 and asmo.eps_o == 2.0
    np.testing.assert_allclose(asmo.alpha_varpi, 0.125 * np.array([1, 1, 0.4]))  # [x, y, ψ]
    np.testing.assert_allclose(asmo._K1, 4.0 * np.eye(3))  # ρ₁ P₁⁻¹ with ρ₁ = 4 P₁
    assert asmo.lmi_max_eig < 0  # (13) with ε₀ = 2, Q_o = I
    assert SlidingModeObserver.disturbance_kind is None and AdaptiveSlidingModeObserver.disturbance_kind is None


def test_lmi_gains_mode():
    smo = SlidingModeObserver(DI, 0.01, gains="lmi", sigma=0.5, eps_o=1.0)
    assert check_lmi(smo.T2, smo.L1, smo.L2, smo.P, sigma=0.5, eps_o=1.0) < 0
    asmo = AdaptiveSlidingModeObserver(DI, 0.01, gains="lmi")
    P = np.block([[asmo.P1, np.zeros((1, 1))], [np.zeros((1, 1)), asmo.P2]])
    assert check_lmi(asmo.T2, asmo.L1, asmo.L2, P, sigma=0.0, eps_o=2.0, Q_o=1.0) < 0
    np.testing.assert_allclose(asmo._K1, 4.0)  # ρ₁ = 4 P₁ follows the LMI's P₁
    t, e = run_di(asmo, dt=0.005, T=6.0)
    assert np.abs(e[t >= 4]).max() < 1e-2
    with pytest.raises(ValueError, match=r"observer LMI \(000 eq\. 25\) infeasible for sigma=2"):
        AdaptiveSlidingModeObserver(DI, 0.01, gains="lmi", sigma_reading="lipschitz")


def test_first_update_does_not_advance_and_wrapped_yaw_is_no_error():
    for obs in (SlidingModeObserver(DI, 0.01), AdaptiveSlidingModeObserver(DI, 0.01)):
        obs.reset(3.0, pose(1.0))
        est = obs.update(3.0, pose(1.0), cmd(50.0))
        assert est.eta[5] == 1.0 and est.eta_dot[5] == 0.0 and est.output_error[0] == 0.0
        assert est.disturbance is None and est.eta.shape == (6,) and est.output_error.shape == (1,)
        keys = {"output_error", "sliding_injection"} if isinstance(obs, SlidingModeObserver) else {"output_error", "varpi_hat", "v1", "v2"}
        assert set(obs.diagnostics) == keys  # the same keys from the first call on (for logging)
        obs.update(3.01, pose(1.1), cmd(0.0))
        assert set(obs.diagnostics) == keys
    # the same trajectory measured unwrapped and wrapped to [−π, π) gives the same estimates
    psi_fn = lambda t: 2.5 + 1.5 * t  # noqa: E731  (crosses π at t ≈ 0.43, 3π at 4.6)
    for make in (SlidingModeObserver, AdaptiveSlidingModeObserver):
        a, b = make(DI, 0.01), make(DI, 0.01)
        wrap = lambda x: (x + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
        a.reset(0.0, pose(psi_fn(0.0))), b.reset(0.0, pose(wrap(psi_fn(0.0))))
        for k in range(400):
            t = k * 0.01
            ea = a.update(t, pose(psi_fn(t)), cmd(0.0))
            eb = b.update(t, pose(wrap(psi_fn(t))), cmd(0.0))
        assert ea.eta_dot[5] == pytest.approx(1.5, abs=5e-2)
        assert eb.eta_dot[5] == pytest.approx(ea.eta_dot[5], abs=1e-9)
        assert abs(eb.output_error[0]) < 1e-2


# ------------------------------------------------------------------ batching, inputs, validation
@pytest.mark.parametrize("make", [SlidingModeObserver, AdaptiveSlidingModeObserver], ids=["smo000", "asmo001"])
def test_batch_of_three_equals_three_separate_runs(make):
    p0 = np.array([0.3, -1.0, 2.0])
    v0 = np.array([0.5, 0.0, -0.7])
    _, eb = run_di(make(DI, 0.01), p0=p0, v0=v0, T=3.0)
    for i in range(3):
        _, ei = run_di(make(DI, 0.01), p0=p0[i], v0=v0[i], T=3.0)
        np.testing.assert_allclose(eb[:, i], ei, rtol=1e-12, atol=1e-13)
    # gains with a batch dimension: one gain set per run
    L1 = np.array([[3.0], [3.7122], [5.0]])
    _, eb = run_di(SlidingModeObserver(DI, 0.01, L1=L1), p0=np.zeros(3), v0=np.ones(3), T=2.0)
    for i in range(3):
        _, ei = run_di(SlidingModeObserver(DI, 0.01, L1=L1[i]), p0=0.0, v0=1.0, T=2.0)
        np.testing.assert_allclose(eb[:, i], ei, rtol=1e-12, atol=1e-13)


def test_inputs_are_not_mutated():
    odin = load_vehicle("odin")
    P1 = np.eye(3) * 1.1546
    kw = dict(P1=P1)
    for obs in (SlidingModeObserver(odin, 0.01), AdaptiveSlidingModeObserver(odin, 0.01, **kw)):
        y0 = np.array([1.0, 2.0, 0.0, 0.0, 0.0, 3.0])
        y1 = y0 + 0.01
        u = np.array([10.0, -5.0, 3.0, 1.0])
        lumped = np.array([0.1, 0.2, 0.3])
        copies = [a.copy() for a in (y0, y1, u, lumped, P1)]
        obs.reset(0.0, y0)
        obs.update(0.0, y0, u)
        est = obs.update(0.01, y1, u, lumped)
        est.eta[:] = 99.0  # mutating the returned estimate does not touch the observer
        assert obs.update(0.02, y1, u).eta[0] != 99.0
        for a, c in zip((y0, y1, u, lumped, P1), copies):
            np.testing.assert_array_equal(a, c)


@pytest.mark.parametrize(
    "cls, kw, name",
    [
        (SlidingModeObserver, dict(T2=-1.0), "T2"),
        (SlidingModeObserver, dict(L1=0.0), "L1"),
        (SlidingModeObserver, dict(L2=-10.0), "L2"),  # T₂L₁ + L₂ < 0: A_o not Hurwitz
        (SlidingModeObserver, dict(rho=-0.1), "rho"),
        (SlidingModeObserver, dict(P=[[1.0, 2.0], [2.0, 1.0]]), "P"),
        (SlidingModeObserver, dict(P=[[1.0, 0.0, 0.0]]), "P"),
        (SlidingModeObserver, dict(delta=-1e-3), "delta"),
        (SlidingModeObserver, dict(gains="feasp"), "gains"),
        (SlidingModeObserver, dict(dt=0.0), "dt"),
        (SlidingModeObserver, dict(L1=[1.0, 2.0]), "L1"),
        (AdaptiveSlidingModeObserver, dict(P1=-1.0), "P1"),
        (AdaptiveSlidingModeObserver, dict(P2=[[1.0, 3.0], [3.0, 1.0]]), "P2"),
        (AdaptiveSlidingModeObserver, dict(rho2=-1.0), "rho2"),
        (AdaptiveSlidingModeObserver, dict(kappa_alpha=-1.0), "kappa_alpha"),
        (AdaptiveSlidingModeObserver, dict(alpha_varpi=-0.1), "alpha_varpi"),
        (AdaptiveSlidingModeObserver, dict(vartheta=0.3), "vartheta"),
        (AdaptiveSlidingModeObserver, dict(L2=-3.0), "L2"),
        (AdaptiveSlidingModeObserver, dict(v2_exponent="half"), "v2_exponent"),
        (AdaptiveSlidingModeObserver, dict(sigma_reading="other"), "sigma_reading"),
        (AdaptiveSlidingModeObserver, dict(adaptation_deadzone=-1.0), "adaptation_deadzone"),
    ],
)
def test_bad_gains_raise_naming_the_parameter(cls, kw, name):
    kw = dict(kw)
    dt = kw.pop("dt", 0.01)
    veh = load_vehicle("odin") if name in ("P2",) else DI
    with pytest.raises(ValueError, match=f"^{name}:"):
        cls(veh, dt, **kw)


# ------------------------------------------------------------------ closed loop
@pytest.mark.parametrize(
    "make",
    [lambda v, dt: SlidingModeObserver(v, dt), lambda v, dt: AdaptiveSlidingModeObserver(v, dt, delta=1e-3)],
    ids=["smo000", "asmo001"],
)
def test_closed_loop_odin_with_pd_has_bounded_estimation_error(make):
    veh = load_vehicle("odin")
    dt = 0.01
    res = run_loop(
        plant=veh, controller=PDController(veh, dt, kp=[200, 200, 40], kd=[300, 300, 40]),
        reference=FigureEight(y0=2.0), actuators=Actuators(veh.thrusters), timing=Timing(8.0, dt, 2),
        eta0=np.array([0.05, 0.05, 0, 0, 0, 0.01]), nu0=np.zeros(6),
        sensors=SensorSuite([Sensor("position"), Sensor("attitude")]), feedback="observer", observer=make(veh, dt),
    )
    assert res.status == "ok"
    err = (res.estimates["eta_dot"] - res.signals["eta_dot"])[:, [0, 1, 5]]
    assert np.all(np.isfinite(err))
    assert np.abs(err[res.t >= 3.0]).max() < 0.03
    assert np.abs(res.estimates["output_error"][res.t >= 3.0]).max() < 1e-2
