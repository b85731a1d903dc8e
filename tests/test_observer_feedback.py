"""Observer feedback mode: estimates are logged beside the truth the simulation computes."""

import numpy as np

from auvftc.environment import Environment, PulseDisturbance
from auvftc.observers.difference import BackwardDifference
from auvftc.references import SetPoint
from auvftc.rotations import jacobian
from auvftc.scenario import scenario_from_text
from auvftc.scenario.build import build
from auvftc.sensors import Sensor, SensorSuite
from auvftc.actuators import Actuators
from auvftc.simulation import Timing, run_loop
from auvftc.controllers import PDController
from auvftc.vehicle import load_vehicle


def _run(disturbance=None, duration=6.0):
    v = load_vehicle("pool_robot_60kg")
    env = Environment(None, [disturbance]) if disturbance is not None else None
    return v, run_loop(
        plant=v, controller=PDController(v, 0.05, kp=40.0, kd=120.0), reference=SetPoint(np.zeros(6)),
        actuators=Actuators(v.thrusters), timing=Timing(duration, 0.05, 5),
        eta0=np.array([0.3, -0.2, 0.1, 0.05, 0.0, 0.2]), nu0=np.zeros(6),
        environment=env, sensors=SensorSuite([Sensor("position"), Sensor("attitude")]),
        feedback="observer", observer=BackwardDifference(v, 0.05), nominal=v,
    )


def test_lumped_truth_is_exactly_the_unmodelled_force():
    """Nominal plant + a known body force d: the true lumped term is J M⁻¹ d (and zero without d)."""
    d = np.array([10.0, -5.0, 3.0, 0.5, -0.4, 0.3])
    v, res = _run(PulseDisturbance(d.tolist(), start=2.0, duration=2.0))
    lumped = res.signals["lumped_acceleration"]
    on = (res.t >= 2.0) & (res.t < 4.0 - 1e-9)
    expected = np.einsum("tij,j->ti", jacobian(res.eta[on]) @ v.M_inv, d)
    np.testing.assert_allclose(lumped[on], expected, atol=1e-9)
    np.testing.assert_allclose(lumped[res.t < 2.0], 0.0, atol=1e-9)


def test_backward_difference_velocity_error_is_first_order_and_logged():
    v, res = _run()
    est = res.estimates["eta_dot"]
    true = res.signals["eta_dot"]
    assert est.shape == true.shape == (res.t.size, 6)
    # (y_k − y_{k−1})/h lags η̇(t_k) by about h/2 · η̈
    err = np.abs(est[2:] - true[2:]).max()
    acc = np.abs(np.diff(true, axis=0) / 0.05).max()
    assert err <= 0.6 * 0.05 * acc + 1e-12


def test_observer_scenario_reports_estimation_metrics():
    text = """\
name: obs
vehicle: pool_robot_60kg
initial: {eta: [0.3, 0.0, 0.0, 0.0, 0.0, 0.0]}
timing: {duration: 8.0, dt_control: 0.05}
reference: {type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
controller: {type: pd, kp: 40.0, kd: 120.0}
feedback: observer
observer: {type: backward_difference}
sensors: {suite: [{kind: position}, {kind: attitude}]}
metrics: {estimation_t_start: 1.0, estimation_tol: 0.01, estimation_early: 2.0}
"""
    res = build(scenario_from_text(text)).run()
    for k in ("est_vel_rms_x", "est_vel_rms_psi", "est_vel_settling", "est_vel_rms_early"):
        assert k in res.metrics and np.isfinite(res.metrics[k]), k
    assert res.metrics["est_vel_settling"] < 8.0
