"""End-to-end behaviour of the disturbed world through scenarios and the loop."""

import numpy as np
import pytest

from auvftc.environment import ConstantCurrent, Environment
from auvftc.references import SetPoint
from auvftc.scenario import ScenarioError, load_scenario, scenario_from_text
from auvftc.scenario.build import build
from auvftc.actuators import Actuators
from auvftc.simulation import Timing, run_loop
from auvftc.vehicle import load_vehicle


class Zero:
    def __init__(self, m):
        self.m = m

    def reset(self, t0, fb, ref):
        pass

    def step(self, t, fb, ref):
        return np.zeros(self.m)

    diagnostics = {}


@pytest.mark.parametrize("name", ["bluerov2_heavy", "odin"])
def test_passive_vehicle_drifts_with_the_current(name):
    """With no thrust, a vehicle ends up moving with the water: ν_r → 0, so η̇ → V_c."""
    v = load_vehicle(name)
    if abs(v.W - v.B) > 1e-9 or np.any(v.r_g != v.r_b) and 2 in v.dofs:
        # make the 6-DOF vehicle neutrally buoyant with CG under CB so that it only drifts
        from dataclasses import replace

        v = replace(v, B=v.W, r_b=np.zeros(3), r_g=np.array([0.0, 0.0, 0.02]))
    vc = ConstantCurrent(speed=0.4, beta=0.6)
    res = run_loop(
        plant=v, controller=Zero(v.m), reference=SetPoint(np.zeros(6)), actuators=Actuators(v.thrusters),
        timing=Timing(400.0, 0.1), eta0=np.zeros(6), nu0=np.zeros(6), environment=Environment(vc),
    )
    assert res.status == "ok"
    eta_dot = res.eta[-1] - res.eta[-2]
    np.testing.assert_allclose(eta_dot[:2] / 0.1, vc.velocity[:2], atol=2e-3)
    # BlueROV2 has quadratic-only yaw damping, so a transient yaw rate decays like 1/t
    assert abs(res.nu[-1, 5]) < 5e-3


BASE = """\
name: dw
vehicle: rexrov_ropos
timing: {duration: 4.0, dt_control: 0.02}
reference: {type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
controller: {type: pd, kp: 2000.0, kd: 3000.0}
feedback: measured
environment:
  current: {type: gauss_markov, mu: 3.0, w_mean: -0.8, w_variance: 0.5, alpha: 0.78, beta: 0.52}
sensors:
  suite:
    - {kind: position, white_sigma: 0.01}
    - {kind: attitude, white_sigma: 0.001}
    - {kind: dvl, white_variance: 0.01, random_walk: 0.5, random_walk_unit: m_per_s_per_sqrt_hour}
    - {kind: gyro, white_variance: 0.01}
  filter: {type: wavelet, window: 64}
  faults:
    - {type: freeze, channel: u, onset: 2.0, value: 0.2}
actuators:
  faults:
    - {type: loss_of_effectiveness, thrusters: [0], magnitude: 0.25, onset: 1.0}
"""


def _run(text):
    return build(scenario_from_text(text, "dw.yaml")).run()


def test_same_seed_bit_identical_different_seed_differs():
    a = _run(BASE + "seed: 5\n")
    b = _run(BASE + "seed: 5\n")
    c = _run(BASE + "seed: 6\n")
    for key in ("eta", "nu", "u_cmd"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key))
    np.testing.assert_array_equal(a.signals["y"], b.signals["y"])
    assert not np.array_equal(a.eta, c.eta)
    assert not np.array_equal(a.signals["y"], c.signals["y"])


def test_logs_truth_measurements_filtered_and_fault_flags():
    r = _run(BASE)
    T = r.t.size
    assert r.signals["y"].shape == (T, 12) and r.signals["y_filtered"].shape == (T, 12)
    # the DVL surge channel is stuck at 0.2 from t = 2 s; the truth is not
    after = r.t >= 2.0
    dvl_u = r.signals["y"][after, 6]
    assert np.all(np.abs(dvl_u - 0.2) < 0.5)  # 0.2 plus noise (σ = 0.1) only
    np.testing.assert_array_equal(r.signals["sensor_faults_active"][:, 0], r.t >= 2.0)
    np.testing.assert_array_equal(r.signals["thruster_faults_active"][:, 0], r.t >= 1.0)
    # thruster 0 delivers exactly 75 % of its saturated command after onset, 100 % before
    sat = np.clip(r.u_cmd[:, 0], -900, 900)
    np.testing.assert_allclose(r.u_applied[r.t < 1.0, 0], sat[r.t < 1.0])
    np.testing.assert_allclose(r.u_applied[r.t >= 1.0, 0], 0.75 * sat[r.t >= 1.0])
    # the current is logged and acts only in the plant
    assert r.signals["v_c"].shape == (T, 3) and np.all(np.isfinite(r.signals["v_c"][:-1]))


@pytest.mark.parametrize(
    "old,new,path,words",
    [
        ("thrusters: [0]", "thrusters: [8]", "actuators.faults[0].thrusters", "does not exist"),
        ("magnitude: 0.25, onset: 1.0", "magnitude: 0.25, onset: 9.0", "actuators.faults[0].onset", "after the end of the run"),
        ("w_variance: 0.5", "w_variance: -0.5", "environment.current.w_variance", "≥ 0"),
        ("channel: u, onset: 2.0", "channel: speed, onset: 2.0", "sensors.faults[0].channel", "must be one of"),
        ("{kind: gyro, white_variance: 0.01}", "{kind: sonar}", "sensors.suite[3].kind", ""),
        ("{kind: gyro, white_variance: 0.01}", "{kind: gyro, white_variance: -1.0}", "sensors.suite[3].white_variance", ""),
        ("filter: {type: wavelet, window: 64}", "filter: {type: wavelet, window: 64, wavelet: haar9}", "sensors.filter.wavelet", ""),
        ("    - {kind: gyro, white_variance: 0.01}\n", "", "feedback", "no sensor measures p, q, r"),
        ("magnitude: 0.25", "magnitude: 1.25", "actuators.faults[0].magnitude", "[0, 1]"),
    ],
)
def test_malformed_disturbed_world_rejected(old, new, path, words):
    assert old in BASE
    with pytest.raises(ScenarioError) as info:
        scenario_from_text(BASE.replace(old, new), "dw.yaml")
    msg = str(info.value)
    assert f" {path}:" in msg, msg
    assert words in msg, msg


def test_bundled_study_scenarios_show_the_faults():
    """The 004 PD scenario is worse with its actuator faults than without them (roll: +30 N m at 50 % effectiveness)."""
    from auvftc.cli import _without_faults

    sc = load_scenario("pd_004_torpedo_faults")
    sc.model.timing.duration = 40.0
    faulty = build(sc).run()
    clean = build(_without_faults(sc)).run()
    assert faulty.metrics["rms_phi"] > 3 * clean.metrics["rms_phi"]
