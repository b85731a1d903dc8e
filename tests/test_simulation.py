"""The closed loop (simulation.run_loop): RK4 order, divergence detection, zero-order hold,
saturation before the plant and isolation of the plant state from the controller.

Expected values come from closed-form solutions of a 1-DOF yaw vehicle with linear
damping only, m ṙ + d r = N, whose exact solution under a piecewise-constant N is known.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvftc.actuators import ThrusterConfig
from auvftc.references import SetPoint
from auvftc.actuators import Actuators
from auvftc.simulation import PHASES, Divergence, DivergenceLimits, Timing, run_loop
from auvftc.vehicle import VehicleModel, load_vehicle

M_YAW, D_YAW = 2.0, 2.0  # time constant m/d = 1 s


def linear_vehicle(dofs=(5,), limit=100.0, mass=(60.0, 60.0, 60.0, 5.0, 5.0, M_YAW), damp=(10.0, 10.0, 10.0, 2.0, 2.0, D_YAW)):
    """Decoupled vehicle with linear damping only and no restoring forces."""
    return VehicleModel(
        name="linear", dofs=dofs, M_RB=np.diag(mass), M_A=np.zeros((6, 6)), D_L=np.diag(damp), D_Q=np.zeros(6),
        W=0.0, B=0.0, r_g=np.zeros(3), r_b=np.zeros(3), thrusters=ThrusterConfig.generalized_force(-limit, limit),
    )


class FnController:
    """u = fn(t, feedback); records every call."""

    def __init__(self, fn):
        self.fn = fn
        self.calls = []

    def reset(self, t0, feedback, ref):
        pass

    def step(self, t, feedback, ref):
        self.calls.append(t)
        return np.asarray(self.fn(t, feedback), dtype=float)

    @property
    def diagnostics(self):
        return {}


def yaw_torque(value):
    def fn(t, fb):
        u = np.zeros(np.shape(fb.eta)[:-1] + (6,))
        u[..., 5] = value(t) if callable(value) else value
        return u

    return fn


def run_yaw(controller, duration, dt_control, substeps, limit=100.0, **kw):
    veh = linear_vehicle(limit=limit)
    return run_loop(
        plant=veh, controller=controller, reference=SetPoint(np.zeros(6)), actuators=Actuators(veh.thrusters),
        timing=Timing(duration, dt_control, substeps), eta0=np.zeros(6), nu0=np.zeros(6), **kw,
    )


# ---------------------------------------------------------------- RK4 order
def test_rk4_global_error_is_fourth_order():
    """Constant torque N: r(t) = (N/d)(1 − e^{−dt/m}), ψ(t) = (N/d)(t − (m/d)(1 − e^{−dt/m}))."""
    N, T = 3.0, 2.0
    a = D_YAW / M_YAW
    errors = []
    for substeps in (1, 2, 4, 8):
        res = run_yaw(FnController(yaw_torque(N)), T, 0.2, substeps)
        assert res.t[-1] == pytest.approx(T)
        r_exact = N / D_YAW * (1 - math.exp(-a * T))
        psi_exact = N / D_YAW * (T - (1 - math.exp(-a * T)) / a)
        errors.append(max(abs(res.nu[-1, 5] - r_exact), abs(res.eta[-1, 5] - psi_exact)))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 12) & (ratios < 20)), (errors, ratios)
    assert errors[-1] < 1e-7


# ------------------------------------------------------------ zero-order hold
def test_zero_order_hold_and_saturation_before_plant():
    """u_k = 4 sin(2 t_k) clipped to ±3 is held over each 0.5 s period; the plant then follows
    the exact piecewise-constant solution, not the one of a continuously varying torque."""
    dt, T, limit = 0.5, 5.0, 3.0
    ctrl = FnController(yaw_torque(lambda t: 4.0 * math.sin(2.0 * t)))
    res = run_yaw(ctrl, T, dt, 50, limit=limit)
    t = res.t
    np.testing.assert_allclose(t, np.arange(11) * dt, atol=1e-12)
    # the controller runs exactly once per control period, at t_k
    np.testing.assert_allclose(ctrl.calls, t, atol=0)
    u_cmd = 4.0 * np.sin(2.0 * t)
    np.testing.assert_allclose(res.u_cmd[:, 5], u_cmd, atol=1e-15)
    assert np.any(np.abs(u_cmd) > limit)
    np.testing.assert_allclose(res.u_applied[:, 5], np.clip(u_cmd, -limit, limit), atol=0)
    # τ logged = B u_applied (B = I for a generalized-force actuator)
    np.testing.assert_allclose(res.tau, res.u_applied @ np.eye(6).T, atol=0)
    # exact ZOH recursion for m ṙ + d r = τ_k, ψ̇ = r
    a, e = D_YAW / M_YAW, math.exp(-D_YAW / M_YAW * dt)
    r = np.zeros(len(t))
    psi = np.zeros(len(t))
    for k in range(len(t) - 1):
        tk = np.clip(u_cmd[k], -limit, limit)
        r_inf = tk / D_YAW
        r[k + 1] = r_inf + (r[k] - r_inf) * e
        psi[k + 1] = psi[k] + r_inf * dt + (r[k] - r_inf) * (1 - e) / a
    np.testing.assert_allclose(res.nu[:, 5], r, atol=1e-8)
    np.testing.assert_allclose(res.eta[:, 5], psi, atol=1e-8)
    # inactive DOFs stay zero
    np.testing.assert_array_equal(res.eta[:, :5], 0.0)


# ------------------------------------------------------------------ divergence
def _exact_crossing(K, m, d, v0, h, bound):
    """First sample time at which the exact ZOH recursion of m v̇ + d v = K v_k exceeds `bound`."""
    e = math.exp(-d / m * h)
    v, k = v0, 0
    while abs(v) <= bound:
        v = v * e + K * v / d * (1 - e)
        k += 1
    return k * h


def test_destabilising_controller_diverges_and_others_do_not():
    """Positive velocity feedback u = K ν (K > d) makes the speed grow; run 1 (K = 0) stays ok."""
    veh = linear_vehicle(dofs=(0, 1, 2, 3, 4, 5))
    K = np.array([[50.0], [0.0]])
    ctrl = FnController(lambda t, fb: K * fb.nu)
    nu0 = np.array([[0.1, 0, 0, 0, 0, 0], [0.1, 0, 0, 0, 0, 0]])
    limits = DivergenceLimits()
    dt, T = 0.05, 15.0
    res = run_loop(
        plant=veh, controller=ctrl, reference=SetPoint(np.zeros(6)), actuators=Actuators(veh.thrusters, saturation=False),
        timing=Timing(T, dt, 2), eta0=np.zeros((2, 6)), nu0=nu0, limits=limits,
    )
    assert res.status.tolist() == ["diverged", "ok"]
    assert "speed" in res.reason[0] and f"{limits.max_speed:g} m/s" in res.reason[0]
    assert res.reason[0].endswith(Divergence.SPEED.message(limits))
    assert res.reason[1] == ""
    td = res.t_diverged[0]
    assert np.isnan(res.t_diverged[1])
    assert td == pytest.approx(_exact_crossing(50.0, 60.0, 10.0, 0.1, dt, limits.max_speed), abs=1e-9)
    assert f"{td:.3f}" in res.reason[0]
    # valid ends at the last good sample, before t_diverged
    np.testing.assert_array_equal(res.valid[0], res.t < td - 1e-9)
    assert res.valid[1].all()
    good = res.nu[0][res.valid[0]]
    assert np.all(np.isfinite(good)) and np.abs(good).max() <= limits.max_speed
    # the diverged run is frozen at its last good state
    last = np.flatnonzero(res.valid[0])[-1]
    np.testing.assert_array_equal(res.nu[0, last + 1 :], np.broadcast_to(res.nu[0, last], res.nu[0, last + 1 :].shape))


def test_single_run_rate_divergence_stops_the_loop():
    veh = linear_vehicle()
    ctrl = FnController(lambda t, fb: np.array([0, 0, 0, 0, 0, 40.0 * fb.nu[5]]))  # K = 40 > d = 2
    limits = DivergenceLimits(max_rate=5.0)
    res = run_loop(
        plant=veh, controller=ctrl, reference=SetPoint(np.zeros(6)), actuators=Actuators(veh.thrusters, saturation=False),
        timing=Timing(20.0, 0.05), eta0=np.zeros(6), nu0=np.array([0, 0, 0, 0, 0, 0.01]), limits=limits,
    )
    assert res.status == "diverged"
    assert res.status.shape == () and res.valid.shape == res.t.shape
    reason = str(res.reason.item())  # 0-d array for a single run
    assert "angular rate" in reason and "5 rad/s" in reason
    assert reason.endswith(Divergence.RATE.message(limits))
    td = float(res.t_diverged)
    assert 0 < td < 20.0
    assert td == pytest.approx(_exact_crossing(40.0, M_YAW, D_YAW, 0.01, 0.05, 5.0), abs=1e-9)
    np.testing.assert_array_equal(res.valid, res.t < td - 1e-9)
    # the loop stopped: the controller was not called after the divergence
    assert max(ctrl.calls) < td
    assert np.all(np.isfinite(res.nu[res.valid]))


def test_pitch_bound_diverges_with_reason():
    veh = linear_vehicle(dofs=(0, 1, 2, 3, 4, 5))
    ctrl = FnController(lambda t, fb: np.zeros(6))
    res = run_loop(
        plant=veh, controller=ctrl, reference=SetPoint(np.zeros(6)), actuators=Actuators(veh.thrusters),
        timing=Timing(3.0, 0.05), eta0=np.zeros(6), nu0=np.array([0, 0, 0, 0, 1.0, 0]),
    )
    # q(t) = e^{−0.4 t}: θ(t) = 2.5 (1 − e^{−0.4 t}) reaches 85° = 1.4835 rad at t = 2.24 s
    assert res.status == "diverged"
    reason = str(res.reason.item())
    assert "pitch" in reason and "85" in reason
    assert reason.endswith(Divergence.PITCH.message(DivergenceLimits()))
    t_cross = -math.log(1 - math.radians(85.0) / 2.5) / 0.4
    assert t_cross < float(res.t_diverged) <= t_cross + 0.05 + 1e-9


def test_position_bound_diverges_with_reason():
    """u(t) = e^{−t/6} (m = 60 kg, d = 10 kg/s): x(t) = 6 (1 − e^{−t/6}) leaves a ±3 m box at t = 6 ln 2."""
    veh = linear_vehicle(dofs=(0, 1, 2, 3, 4, 5))
    limits = DivergenceLimits(max_position=3.0)
    res = run_loop(
        plant=veh, controller=FnController(lambda t, fb: np.zeros(6)), reference=SetPoint(np.zeros(6)),
        actuators=Actuators(veh.thrusters), timing=Timing(6.0, 0.05), eta0=np.zeros(6),
        nu0=np.array([1.0, 0, 0, 0, 0, 0]), limits=limits,
    )
    assert res.status == "diverged"
    reason = str(res.reason.item())
    assert "position" in reason and "±3 m" in reason
    assert reason.endswith(Divergence.POSITION.message(limits))
    t_cross = 6.0 * math.log(2.0)
    assert t_cross < float(res.t_diverged) <= t_cross + 0.05 + 1e-9


def test_overflowing_state_diverges_as_non_finite():
    """A finite yaw torque of 1.7e308 N·m from t = 0.5 s on (m = 2 kg·m², no saturation): the RK4
    sum k1 + 2k2 overflows to inf in the period after 0.5 s; no bound is checked before finiteness."""
    veh = linear_vehicle()
    ctrl = FnController(yaw_torque(lambda t: 1.7e308 if t > 0.5 - 1e-9 else 0.0))
    res = run_loop(
        plant=veh, controller=ctrl, reference=SetPoint(np.zeros(6)), actuators=Actuators(veh.thrusters, saturation=False),
        timing=Timing(2.0, 0.05), eta0=np.zeros(6), nu0=np.zeros(6),
    )
    assert res.status == "diverged"
    reason = str(res.reason.item())
    assert "non-finite state" in reason and reason.endswith(Divergence.NON_FINITE.message(DivergenceLimits()))
    assert float(res.t_diverged) == pytest.approx(0.55, abs=1e-9)
    np.testing.assert_array_equal(res.valid, res.t < 0.5 + 1e-9)
    assert np.isfinite(res.nu[res.valid]).all()


def test_every_divergence_reason_names_its_bound():
    """Each member's message says what was exceeded and by which bound (with its unit)."""
    limits = DivergenceLimits(max_speed=1.5, max_rate=2.5, max_position=3.5, max_pitch=math.radians(60.0))
    expected = {
        Divergence.NON_FINITE: ("non-finite state",),
        Divergence.SPEED: ("linear speed", "1.5 m/s"),
        Divergence.RATE: ("angular rate", "2.5 rad/s"),
        Divergence.POSITION: ("position", "±3.5 m"),
        Divergence.PITCH: ("pitch", "60°"),
        Divergence.COMMAND: ("command", "not finite"),
    }
    assert set(expected) == set(Divergence)
    for member, words in expected.items():
        message = member.message(limits)
        assert all(w in message for w in words), (member, message)
    assert 0 not in set(Divergence)  # 0 is the code of a run that did not diverge


# ------------------------------------------------------- controller isolation
class Mutator:
    """Returns a command computed from the feedback, then vandalises every array it was given."""

    def __init__(self, vehicle, in_reset=False, in_step=True):
        self.vehicle, self.in_reset, self.in_step = vehicle, in_reset, in_step

    def _vandalise(self, feedback, ref):
        for arr in (feedback.eta, feedback.nu, feedback.eta_dot, *ref):
            arr[...] = 1.0e3

    def reset(self, t0, feedback, ref):
        if self.in_reset:
            self._vandalise(feedback, ref)

    def step(self, t, feedback, ref):
        u = -20.0 * np.asarray(feedback.nu) @ self.vehicle.input_matrix  # some velocity damping, (..., m)
        if self.in_step:
            self._vandalise(feedback, ref)
        return np.clip(u, -10, 10)

    @property
    def diagnostics(self):
        return {}


def _isolation_runs(**mutator_kw):
    veh = load_vehicle("pool_robot_60kg")
    eta0 = np.array([0.2, -0.1, 0.3, 0.05, -0.05, 0.4])
    nu0 = np.array([0.3, -0.2, 0.1, 0.05, 0.05, -0.1])
    kw = dict(plant=veh, reference=SetPoint(np.zeros(6)), actuators=Actuators(veh.thrusters), timing=Timing(2.0, 0.05, 2))
    eta0_c, nu0_c = eta0.copy(), nu0.copy()
    clean = run_loop(controller=Mutator(veh, in_step=False), eta0=eta0, nu0=nu0, **kw)
    dirty = run_loop(controller=Mutator(veh, **mutator_kw), eta0=eta0, nu0=nu0, **kw)
    # the caller's initial state is not modified either
    np.testing.assert_array_equal(eta0, eta0_c)
    np.testing.assert_array_equal(nu0, nu0_c)
    return clean, dirty


def test_controller_mutating_feedback_in_step_does_not_change_plant():
    clean, dirty = _isolation_runs(in_step=True)
    assert clean.status == dirty.status == "ok"
    np.testing.assert_array_equal(dirty.eta, clean.eta)
    np.testing.assert_array_equal(dirty.nu, clean.nu)
    np.testing.assert_array_equal(dirty.u_cmd, clean.u_cmd)


def test_controller_mutating_feedback_in_reset_does_not_change_plant():
    clean, dirty = _isolation_runs(in_reset=True, in_step=False)
    np.testing.assert_array_equal(dirty.eta, clean.eta)
    np.testing.assert_array_equal(dirty.nu, clean.nu)


# ---------------------------------------------------------------------- misc
@pytest.mark.parametrize(
    "kw", [dict(duration=0.0, dt_control=0.1), dict(duration=1.0, dt_control=0.0), dict(duration=1.0, dt_control=0.1, substeps=0),
           dict(duration=0.1, dt_control=1.0)]
)
def test_timing_rejects_bad_values(kw):
    with pytest.raises(ValueError, match="timing"):
        Timing(**kw)


def test_timing_dt_plant_and_steps():
    tm = Timing(10.0, 0.1, 4)
    assert tm.dt_plant == pytest.approx(0.025)
    assert tm.n_steps == 100


def test_batched_run_equals_single_runs():
    veh = load_vehicle("pool_robot_60kg")
    rng = np.random.default_rng(5)
    eta0 = rng.uniform(-0.3, 0.3, size=(3, 6))
    nu0 = rng.uniform(-0.2, 0.2, size=(3, 6))
    kw = dict(plant=veh, reference=SetPoint(np.zeros(6)), actuators=Actuators(veh.thrusters), timing=Timing(1.0, 0.05, 2))
    batch = run_loop(controller=Mutator(veh, in_step=False), eta0=eta0, nu0=nu0, **kw)
    assert batch.eta.shape == (3, 21, 6) and batch.u_cmd.shape == (3, 21, 6)
    for i in range(3):
        one = run_loop(controller=Mutator(veh, in_step=False), eta0=eta0[i], nu0=nu0[i], **kw)
        assert one.eta.shape == (21, 6)
        np.testing.assert_allclose(batch.eta[i], one.eta, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(batch.nu[i], one.nu, rtol=1e-13, atol=1e-13)


class Overflowing:
    """A controller whose internal state overflows after a while (its command becomes inf)."""

    def __init__(self, m, at):
        self.m, self.at = m, at

    def reset(self, t0, feedback, ref):
        pass

    def step(self, t, feedback, ref):
        return np.full(self.m, np.inf if t >= self.at else 0.0)

    diagnostics = {}


def test_non_finite_command_stops_the_run_even_though_saturation_would_hide_it():
    v = load_vehicle("pool_robot_60kg")
    res = run_loop(plant=v, controller=Overflowing(v.m, 0.5), reference=SetPoint(np.zeros(6)), actuators=Actuators(v.thrusters),
                   timing=Timing(2.0, 0.05), eta0=np.zeros(6), nu0=np.zeros(6))
    assert res.status == "diverged"
    assert "not finite" in str(res.reason) and abs(float(res.t_diverged) - 0.5) < 1e-9
    assert str(res.reason).endswith(Divergence.COMMAND.message(DivergenceLimits()))
    assert res.valid[res.t < 0.5].all() and not res.valid[res.t > 0.5].any()


# ------------------------------------------------------------------ phase timer
def test_phase_times_cover_every_phase_and_do_not_change_the_run():
    times = {"control": 0.0}  # an existing entry is added to, not replaced
    timed = run_yaw(FnController(yaw_torque(lambda t: math.sin(t))), 1.0, 0.1, 2, phase_times=times)
    plain = run_yaw(FnController(yaw_torque(lambda t: math.sin(t))), 1.0, 0.1, 2)
    assert set(times) == set(PHASES)
    assert all(v > 0.0 for v in times.values()), times
    assert sum(times.values()) <= timed.wall_time
    for name in ("eta", "nu", "u_cmd", "u_applied", "tau", "valid"):
        np.testing.assert_array_equal(getattr(timed, name), getattr(plain, name))
