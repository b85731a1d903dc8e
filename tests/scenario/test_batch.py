"""Merged batches (`scenario.batch`): every registered component, merged along the batch axis,
gives each run exactly what that run gives simulated alone.

Each case builds B runs that differ in the numeric parameters of its components, simulates
them as one merged batch and one by one, and compares run by run: status, the state, both
commands, the estimates, every logged signal (measurements, current, disturbance force,
fault flags, estimation truth) and the metrics. B = 6 is the number of DOFs, so a per-run
parameter broadcast along the DOF axis instead of the batch axis does not fail loudly: it
gives wrong numbers, which the comparison catches. One case uses B = 7.

Each case also checks that its runs differ from each other, so that the variations act
within the (short) simulated window; fault onsets fall inside it, and the stateful faults
(stuck thruster and frozen sensor holding the value seen at onset) have a different onset
in every run.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from auvftc.scenario import load_scenario, scenario_from_text
from auvftc.scenario.batch import NotBatchable, build_batch
from auvftc.scenario.build import build

_CORE = ("eta", "nu", "u_cmd", "u_applied")


# ----------------------------------------------------------------------------- helpers


def _set(data: dict, path: str, value) -> None:
    """data[path] = value for a dotted path with list indices (``actuators.faults.0.onset``)."""
    *keys, last = path.split(".")
    for k in keys:
        data = data[int(k)] if k.isdigit() else data[k]
    data[int(last) if last.isdigit() else last] = value


def _runs(base: dict, per_run: dict, B: int = 6) -> list:
    """B scenarios: `base` with, for run i, every ``path: f`` of `per_run` set to f(i)."""
    out = []
    for i in range(B):
        data = copy.deepcopy(base)
        data["name"] = f"run{i}"
        for path, f in per_run.items():
            _set(data, path, f(i))
        out.append(scenario_from_text(yaml.safe_dump(data), f"run{i}", check=False))
    return out


def _bundled(name: str, duration: float, dt_control: float | None = None, substeps: int | None = None) -> dict:
    data = yaml.safe_load(load_scenario(name).text)
    data["timing"]["duration"] = duration
    if dt_control is not None:
        data["timing"]["dt_control"] = dt_control
    if substeps is not None:
        data["timing"]["substeps"] = substeps
    m = data.setdefault("metrics", {})
    m["t_start"] = 0.0
    m.pop("estimation_t_end", None)
    return data


def _close(actual, desired, what: str) -> None:
    actual, desired = np.asarray(actual), np.asarray(desired)
    assert actual.shape == desired.shape, what
    if desired.dtype == bool:
        np.testing.assert_array_equal(actual, desired, err_msg=what)
        return
    finite = np.isfinite(desired)
    scale = float(np.max(np.abs(desired[finite]))) if finite.any() else 1.0
    np.testing.assert_allclose(actual, desired, rtol=1e-9, atol=1e-10 * scale, equal_nan=True, err_msg=what)


def _assert_batch_equals_single_runs(scenarios):
    """Simulate `scenarios` merged and one by one; every row must be its own single run. Returns the batch."""
    res = build_batch(scenarios).run()
    assert res.batch_shape == (len(scenarios),)
    for i, sc in enumerate(scenarios):
        one = build(sc).run()
        assert res.status[i] == one.status, f"run {i}: {res.reason[i]} / {one.reason}"
        n = int(one.valid.sum())  # samples before a divergence
        for name in _CORE:
            _close(getattr(res, name)[i, :n], getattr(one, name)[:n], f"run {i}: {name}")
        assert one.estimates.keys() == res.estimates.keys()
        for k, v in one.estimates.items():
            _close(res.estimates[k][i, :n], v[:n], f"run {i}: estimate {k}")
        assert one.signals.keys() == res.signals.keys()
        for k, v in one.signals.items():
            _close(res.signals[k][i, :n], v[:n], f"run {i}: signal {k}")
        for k, v in one.metrics.items():
            if k == "status":
                assert res.metrics[k][i] == v
            else:
                _close(np.asarray(res.metrics[k])[i], v, f"run {i}: metric {k}")
    # the variations act within the window: no two runs are alike
    for i in range(len(scenarios)):
        for j in range(i):
            assert not np.allclose(res.u_applied[i], res.u_applied[j], equal_nan=True), f"runs {j} and {i} coincide"
    return res


def _first_on(flags: np.ndarray) -> np.ndarray:
    """Index of the first sample at which each run's flag (B, T) is set."""
    return np.argmax(flags, axis=-1)


# ----------------------------------------------------------------------------- scenarios

_HELIX = """
name: helix
vehicle: bluerov2_heavy
initial: {eta: [2.5, 0.0, 0.0, 0.0, 0.0, 1.5]}
timing: {duration: 2.0, dt_control: 0.01}
reference:
  type: sinusoid
  amplitude: [2.0, 2.0, 0.0, 0.0, 0.0, 0.0]
  omega: [0.1, 0.1, 0.0, 0.0, 0.0, 0.0]
  phase: [1.5707963267948966, 0.0, 0.0, 0.0, 0.0, 0.0]
  offset: [0.0, 0.0, 0.0, 0.0, 0.0, 1.5707963267948966]
  rate: [0.0, 0.0, 0.02, 0.0, 0.0, 0.1]
controller:
  type: pd
  kp: [100.0, 100.0, 100.0, 4.0, 4.0, 4.0]
  kd: [60.0, 60.0, 60.0, 2.0, 2.0, 2.0]
  ki: [40.0, 40.0, 40.0, 1.0, 1.0, 1.0]
metrics: {t_start: 0.0, tol: 0.05}
"""


def _helix() -> dict:
    return yaml.safe_load(_HELIX)


def _case_sinusoid_environment_thruster_faults(tmp_path):
    """Sinusoid reference, PD gains, constant current, sinusoid (2 rows, inertial), pulse and
    table disturbances, and the four thruster faults (two profiles of loss of effectiveness;
    stuck at a value and holding the command at onset)."""
    table = tmp_path / "tau.csv"
    table.write_text("t,X,Y,Z,K,M,N\n0.0,0,0,0,0,0,0\n0.5,8,4,0,0,0,1\n1.5,-4,0,2,0,0,0\n")
    d = _helix()
    d["controller"]["allocation_weights"] = [1.0] * 8
    d["environment"] = {
        "current": {"type": "constant", "speed": 0.3, "alpha": 0.1, "beta": 0.5},
        "disturbances": [
            {"type": "sinusoid", "frame": "inertial", "amplitude": [[5, 5, 0, 0, 0, 1], [1, 1, 1, 0, 0, 0]],
             "omega": [[0.5, 0.3, 0, 0, 0, 1], [2, 2, 2, 0, 0, 0]], "offset": [1, 0, 0, 0, 0, 0]},
            {"type": "pulse", "force": [10, 10, 0, 0, 0, 0], "start": 0.5, "duration": 0.5},
            {"type": "table", "path": str(table)},
            {"type": "pulse", "force": [0, 0, 5, 0, 0, 1], "start": 0.4, "duration": 0.5},  # duration per run only
        ],
    }
    d["actuators"] = {"saturation": True, "faults": [
        {"type": "loss_of_effectiveness", "thrusters": [0, 2], "magnitude": [0.3, 0.5], "onset": 0.5,
         "profile": "ramp", "ramp_duration": 0.5, "end": 1.8},
        {"type": "loss_of_effectiveness", "thrusters": [1], "magnitude": 0.4, "onset": 0.5,
         "profile": "incipient", "time_constant": 0.5},
        {"type": "stuck", "thrusters": [3], "onset": 0.5},
        {"type": "stuck", "thrusters": [4], "onset": 0.5, "value": 3.0},
        {"type": "bias", "thrusters": [5, 6], "bias": [5.0, -5.0], "onset": 0.3, "end": 1.5},
        {"type": "generalized", "thrusters": [7], "effectiveness": 0.6, "offset": 3.0, "rate": 5.0, "onset": 0.4},
        # one onset for all runs, per-run profile times
        {"type": "loss_of_effectiveness", "thrusters": [6], "magnitude": 0.3, "onset": 0.6,
         "profile": "incipient", "time_constant": 0.5},
        {"type": "loss_of_effectiveness", "thrusters": [7], "magnitude": 0.3, "onset": 0.6,
         "profile": "ramp", "ramp_duration": 0.5},
    ]}
    per_run = {
        "reference.amplitude": lambda i: [2.0 + 0.1 * i, 2.0, 0, 0, 0, 0],
        "reference.omega": lambda i: [0.1, 0.1 + 0.02 * i, 0, 0, 0, 0],
        "reference.phase": lambda i: [1.5707963267948966, 0.1 * i, 0, 0, 0, 0],
        "reference.offset": lambda i: [0.05 * i, 0, 0, 0, 0, 1.5707963267948966],
        "reference.rate": lambda i: [0, 0, 0.02 + 0.01 * i, 0, 0, 0.1],
        "controller.kp": lambda i: [100.0 + 10 * i, 100.0, 100.0, 4.0, 4.0, 4.0 + 0.5 * i],
        "controller.kd": lambda i: 60.0 - 2 * i,
        "controller.allocation_weights": lambda i: [1.0 + 0.2 * i] + [1.0] * 7,
        "initial.eta": lambda i: [2.5 + 0.05 * i, -0.05 * i, 0, 0, 0, 1.5],
        "environment.current.speed": lambda i: 0.1 + 0.05 * i,
        "environment.current.alpha": lambda i: 0.1 * i,
        "environment.current.beta": lambda i: 0.2 * i,
        "environment.disturbances.0.amplitude": lambda i: [[5 + i, 5, 0, 0, 0, 1], [1, 1, 1 + 0.5 * i, 0, 0, 0]],
        "environment.disturbances.0.omega": lambda i: [[0.5, 0.3 + 0.1 * i, 0, 0, 0, 1], [2, 2, 2, 0, 0, 0]],
        "environment.disturbances.0.offset": lambda i: [i, 0, 0, 0, 0, 0],
        "environment.disturbances.1.force": lambda i: [10 + i, 10, 0, 0, 0, 0],
        "environment.disturbances.1.start": lambda i: 0.3 + 0.2 * i,
        "environment.disturbances.1.duration": lambda i: 0.2 + 0.1 * i,
        "environment.disturbances.3.duration": lambda i: 0.1 + 0.2 * i,
        "actuators.faults.0.magnitude": lambda i: [0.1 * i, 0.5],
        "actuators.faults.0.onset": lambda i: 0.2 + 0.1 * i,
        "actuators.faults.0.ramp_duration": lambda i: 0.1 + 0.1 * i,
        "actuators.faults.0.end": lambda i: 1.5 + 0.05 * i,
        "actuators.faults.1.magnitude": lambda i: 0.2 + 0.1 * i,
        "actuators.faults.1.onset": lambda i: 0.3 + 0.1 * i,
        "actuators.faults.1.time_constant": lambda i: 0.2 + 0.1 * i,
        "actuators.faults.2.onset": lambda i: 0.2 + 0.15 * i,
        "actuators.faults.3.onset": lambda i: 0.1 + 0.2 * i,
        "actuators.faults.3.value": lambda i: 1.0 * i,
        "actuators.faults.4.bias": lambda i: [i, -i],
        "actuators.faults.4.onset": lambda i: 0.1 * i,
        "actuators.faults.4.end": lambda i: 1.0 + 0.1 * i,
        "actuators.faults.5.effectiveness": lambda i: 0.9 - 0.1 * i,
        "actuators.faults.5.offset": lambda i: float(i),
        "actuators.faults.5.rate": lambda i: 5.0 + i,
        "actuators.faults.5.onset": lambda i: 0.1 + 0.2 * i,
        "actuators.faults.6.time_constant": lambda i: 0.1 + 0.1 * i,
        "actuators.faults.7.ramp_duration": lambda i: 0.1 + 0.1 * i,
    }
    return d, per_run


def _case_set_point_gauss_markov_plume(tmp_path):
    """Set-point reference near the vent, Gauss–Markov current with a wandering direction
    (one run with σ_β = 0) and clamping, and the hydrothermal plume."""
    d = _helix()
    d["initial"]["eta"] = [205.0, 15.0, 57.0, 0.0, 0.0, 0.0]
    d["reference"] = {"type": "set_point", "eta": [206.0, 16.0, 57.5, 0.0, 0.0, 0.3]}
    d["environment"] = {
        "current": {"type": "gauss_markov", "mu": 3.0, "w_mean": -0.8, "w_variance": 0.5, "alpha": 0.7, "beta": 0.5,
                    "direction_sigma": 0.1, "direction_tau": 10.0},
        "disturbances": [{"type": "plume", "force": 10.0}],
    }
    per_run = {
        "reference.eta": lambda i: [206.0 + 0.1 * i, 16.0, 57.5, 0.0, 0.02 * i, 0.3],
        "initial.eta": lambda i: [205.0, 15.0 - 0.2 * i, 57.0, 0.0, 0.0, 0.0],
        "environment.current.mu": lambda i: 2.0 + 0.2 * i,
        "environment.current.w_mean": lambda i: -0.8 + 0.1 * i,
        "environment.current.w_variance": lambda i: 0.5 + 0.1 * i,
        "environment.current.alpha": lambda i: 0.1 * i,
        "environment.current.beta": lambda i: 0.2 * i,
        "environment.current.v0": lambda i: -0.1 * i,
        "environment.current.v_min": lambda i: -1.0 - 0.1 * i,
        "environment.current.v_max": lambda i: 0.02 * i,
        "environment.current.direction_sigma": lambda i: 0.05 * i,
        "environment.current.direction_tau": lambda i: 5.0 + i,
        "environment.disturbances.0.force": lambda i: 5.0 + 2 * i,  # N; stronger plumes tip the PID-held BlueROV2 past 85° pitch
        "environment.disturbances.0.diameter": lambda i: 20.0 + 2 * i,
        "environment.disturbances.0.x_c": lambda i: 210.0 + i,
        "environment.disturbances.0.y_c": lambda i: 19.0 - i,
        "environment.disturbances.0.z_c": lambda i: 55.0 + 0.5 * i,
        "seed": lambda i: 20 + i,
    }
    return d, per_run


def _case_measured_sensors_faults_low_pass_line_prefilter(tmp_path):
    """Measured feedback: sensor noise parameters, the four sensor faults (bias abrupt and slow,
    gain, frozen at a value and at the value seen before onset, dropout), the low-pass filter,
    a line reference through the reference prefilter (which starts at each run's pose)."""
    d = _helix()
    d["feedback"] = "measured"
    d["reference"] = {"type": "line", "start": [2.5, 0, 0, 0, 0, 1.5], "velocity": [0.1, 0.2, 0, 0, 0, 0.05],
                      "prefilter": {"omega_n": 3.0, "zeta": 0.8}}
    d["sensors"] = {
        "suite": [
            {"kind": "position", "white_sigma": 0.01},
            {"kind": "attitude", "white_sigma": 0.001, "bias": 0.001},
            {"kind": "dvl", "white_variance": 0.0001, "random_walk": 0.5, "random_walk_unit": "m_per_s_per_sqrt_hour", "rate": 50.0},
            {"kind": "gyro", "white_sigma": [0.001, 0.001, 0.002], "random_walk": 0.1, "random_walk_unit": "deg_per_sqrt_hour"},
        ],
        "faults": [
            {"type": "bias", "channel": "r", "bias": -0.01, "onset": 0.5, "profile": "slow", "t1": 1.5},
            {"type": "bias", "channel": "x", "bias": 0.05, "onset": 0.5, "end": 1.5},
            {"type": "gain", "channel": "u", "gain": 0.8, "onset": 0.5, "end": 1.7},
            {"type": "freeze", "channel": "v", "onset": 0.5},
            {"type": "freeze", "channel": "w", "onset": 0.5, "value": 0.1, "end": 1.5},
            {"type": "dropout", "channel": "y", "onset": 0.5, "end": 1.0},
            {"type": "bias", "channel": "q", "bias": 0.01, "onset": 0.3, "profile": "slow", "t1": 1.0},  # t1 per run only
        ],
        "filter": {"type": "low_pass", "time_constant": 0.05},
    }
    per_run = {
        "reference.start": lambda i: [2.5 + 0.1 * i, 0, 0, 0, 0, 1.5],
        "reference.velocity": lambda i: [0.1, 0.2 * i, 0, 0, 0, 0.05],
        "reference.t0": lambda i: 0.1 * i,
        "reference.prefilter.omega_n": lambda i: 2.0 + 0.2 * i,
        "reference.prefilter.zeta": lambda i: 0.7 + 0.05 * i,
        "initial.eta": lambda i: [2.5 - 0.05 * i, 0.05 * i, 0, 0, 0, 1.5],
        "sensors.suite.0.white_sigma": lambda i: 0.005 * (i + 1),
        "sensors.suite.1.bias": lambda i: 0.001 * i,
        "sensors.suite.1.white_sigma": lambda i: [0.001 * (i + 1), 0.001, 0.001],
        "sensors.suite.2.white_variance": lambda i: 0.0001 * (i + 1),
        "sensors.suite.2.random_walk": lambda i: 0.5 + 0.1 * i,
        "sensors.suite.3.random_walk": lambda i: 0.1 + 0.1 * i,
        "sensors.faults.0.bias": lambda i: -0.01 * (i + 1),
        "sensors.faults.0.onset": lambda i: 0.1 + 0.1 * i,
        "sensors.faults.0.t1": lambda i: 1.0 + 0.1 * i,
        "sensors.faults.0.ripple": lambda i: 0.001 * i,
        "sensors.faults.0.w1": lambda i: 1.0 + 0.1 * i,
        "sensors.faults.0.w2": lambda i: 2.0 + 0.1 * i,
        "sensors.faults.1.bias": lambda i: 0.01 * i,
        "sensors.faults.1.onset": lambda i: 0.2 + 0.1 * i,
        "sensors.faults.1.end": lambda i: 1.2 + 0.1 * i,
        "sensors.faults.2.gain": lambda i: 0.5 + 0.05 * i,
        "sensors.faults.2.onset": lambda i: 0.2 + 0.1 * i,
        "sensors.faults.2.end": lambda i: 1.2 + 0.1 * i,
        "sensors.faults.3.onset": lambda i: 0.1 + 0.15 * i,
        "sensors.faults.4.onset": lambda i: 0.1 + 0.15 * i,
        "sensors.faults.4.value": lambda i: 0.05 * i,
        "sensors.faults.4.end": lambda i: 1.2 + 0.1 * i,
        "sensors.faults.5.onset": lambda i: 0.1 + 0.15 * i,
        "sensors.faults.5.end": lambda i: 0.9 + 0.1 * i,
        "sensors.faults.6.t1": lambda i: 0.5 + 0.2 * i,
        "sensors.filter.time_constant": lambda i: 0.02 + 0.01 * i,
        "seed": lambda i: 10 + i,
    }
    return d, per_run


def _case_figure_eight_moving_average(tmp_path):
    """Figure-8 reference (yaw-rate law) and the moving-average filter, with per-run sensor noise."""
    d = _helix()
    d["feedback"] = "measured"
    d["reference"] = {"type": "figure_eight", "x0": 2.5}
    d["sensors"] = {"suite": [{"kind": k, "white_sigma": 0.002} for k in ("position", "attitude", "dvl", "gyro")],
                    "filter": {"type": "moving_average", "window": 5}}
    per_run = {
        "reference.ax": lambda i: 1.0 + 0.1 * i,
        "reference.ay": lambda i: 1.0 + 0.2 * i,
        "reference.wx": lambda i: 0.5 + 0.1 * i,
        "reference.wy": lambda i: 0.25 + 0.01 * i,
        "reference.yaw_rate": lambda i: 0.1 * i,
        "reference.x0": lambda i: 2.5 + 0.1 * i,
        "reference.y0": lambda i: 0.1 * i,
        "reference.z0": lambda i: 0.1 * i,
        "reference.yaw0": lambda i: 1.5 + 0.1 * i,
        "reference.phase_x": lambda i: 0.1 * i,
        "reference.phase_y": lambda i: -0.1 * i,
        "sensors.suite.0.white_sigma": lambda i: 0.002 * (i + 1),
        "seed": lambda i: i,
    }
    return d, per_run


def _case_figure_eight_tangent_wavelet(tmp_path):
    """Figure-8 reference with the tangent heading, and the wavelet filter."""
    d = _helix()
    d["feedback"] = "measured"
    d["reference"] = {"type": "figure_eight", "heading": "tangent", "wx": 0.2, "wy": 0.1,
                      "phase_y": 1.5707963267948966, "x0": 2.5}
    d["sensors"] = {"suite": [{"kind": k, "white_sigma": 0.002} for k in ("position", "attitude", "dvl", "gyro")],
                    "filter": {"type": "wavelet", "wavelet": "db4", "level": 3, "window": 64}}
    per_run = {
        "reference.ax": lambda i: 1.0 + 0.1 * i,
        "reference.wx": lambda i: 0.2 + 0.01 * i,
        "reference.yaw0": lambda i: 0.1 * i,
        "sensors.suite.2.white_sigma": lambda i: 0.002 * (i + 1),
        "seed": lambda i: i,
    }
    return d, per_run


def _case_ntsmc_002(tmp_path):
    """Study 002: adaptive NTSMC, measured feedback through the wavelet filter, Gauss–Markov
    current, DVL frozen at a value, slow gyro bias, loss of effectiveness."""
    d = _bundled("s002_proposed_faults", 2.0)
    per_run = {
        "controller.beta": lambda i: 2.0 + 0.1 * i,
        "controller.gamma": lambda i: 1.01 + 0.01 * i,
        "controller.lambda_1": lambda i: 15.0 - i,
        "controller.k1": lambda i: 8.0 + i,
        "controller.k2": lambda i: 0.8 - 0.05 * i,
        "controller.alpha": lambda i: 0.45 + 0.01 * i,
        "controller.mu": lambda i: 0.5 + 0.01 * i,
        "controller.delta": lambda i: 0.9 + 0.1 * i,
        "controller.q0": lambda i: 0.1 + 0.01 * i,
        "controller.q4": lambda i: 1e-5 * (i + 1),
        "controller.sigma1": lambda i: [0.05 + 0.01 * i] * 6,
        "controller.sigma2": lambda i: 4.0 + i,
        "controller.sigma3": lambda i: 0.01 * (i + 1),
        "controller.rho_init": lambda i: 0.01 * i,
        "controller.leakage": lambda i: 0.01 * i,
        "controller.dead_zone": lambda i: 0.001 * i,
        "actuators.faults.0.magnitude": lambda i: 0.1 + 0.1 * i,
        "actuators.faults.0.onset": lambda i: 0.2 + 0.2 * i,
        "sensors.faults.0.onset": lambda i: 0.2 + 0.2 * i,
        "sensors.faults.0.value": lambda i: 0.2 + 0.01 * i,
        "sensors.faults.1.onset": lambda i: 0.3 + 0.2 * i,
        "sensors.faults.1.bias": lambda i: -0.1 - 0.02 * i,
        "environment.current.w_mean": lambda i: -0.8 + 0.1 * i,
        "seed": lambda i: i,
    }
    return d, per_run


def _case_ismc_mimo_eso_003(tmp_path):
    """Study 003: ESO-based integral SMC with the adaptive MIMO-ESO, noisy pose, force pulse."""
    d = _bundled("s003_ismc", 3.0, dt_control=0.05, substeps=5)
    d["environment"]["disturbances"][0]["start"] = 1.0
    per_run = {
        "controller.K_p": lambda i: [0.55 + 0.05 * i, 1.2, 1.5, 0.5, 0.8, 0.06],
        "controller.K_i": lambda i: [3.0, 0.8 + 0.1 * i, 0.8, 0.6, 0.4, 0.8],
        "controller.K_d": lambda i: 0.1 + 0.01 * i,
        "controller.K_s": lambda i: 0.3 + 0.01 * i,
        "controller.K_sw": lambda i: [0.003 * (1 + i)] * 6,
        "controller.gamma_1": lambda i: 1.0 + 0.1 * i,
        "controller.rho_1_0": lambda i: 0.01 * i,
        "observer.w0": lambda i: 1.5 + 0.1 * i,
        "observer.gamma2": lambda i: 1.5 + 0.1 * i,
        "observer.c1": lambda i: 0.8 + 0.05 * i,
        "observer.boundary_layer": lambda i: 0.001 * i,
        "observer.rho2_leakage": lambda i: 0.01 * i,
        "observer.rho2_dead_zone": lambda i: 0.001 * i,
        "environment.disturbances.0.start": lambda i: 0.5 + 0.3 * i,
        "sensors.suite.0.white_sigma": lambda i: 0.002 * (i + 1),
        "seed": lambda i: i,
    }
    return d, per_run


def _case_pd_backward_difference_waypoints(tmp_path):
    """PD with the backward-difference velocity (study 003's baseline) on a waypoint spline
    whose times and points differ per run."""
    d = _bundled("s003_pd", 3.0, dt_control=0.05, substeps=5)
    d["environment"]["disturbances"][0]["start"] = 1.0
    d["reference"] = {"type": "waypoints", "times": [0.0, 1.0, 2.5],
                      "points": [[1.2, 1.6, 0.5, 0, 0, 0], [1.3, 1.5, 0.6, 0, 0, 0.1], [1.5, 1.4, 0.6, 0, 0, 0.2]]}
    per_run = {
        "reference.times": lambda i: [0.0, 1.0 + 0.1 * i, 2.5],
        "reference.points": lambda i: [[1.2, 1.6, 0.5, 0, 0, 0], [1.3 + 0.05 * i, 1.5, 0.6, 0, 0, 0.1],
                                       [1.5, 1.4, 0.6, 0, 0, 0.2 - 0.05 * i]],
        "controller.kp": lambda i: [30.45 + i, 31.75, 33.525, 32.62, 33.87, 33.87],
        "controller.kd": lambda i: [121.8, 127.0 + 2 * i, 134.1, 65.24, 67.74, 67.74],
        "sensors.suite.0.white_sigma": lambda i: 0.002 * (i + 1),
        "seed": lambda i: i,
    }
    return d, per_run


def _case_fixed_time_fteso_survey_004(tmp_path):
    """Study 004: fixed-time SMC with the adaptive FTESO, generalized actuator fault, sinusoid
    disturbance, and a short hydrothermal survey whose encircle starts at 1.2 s."""
    d = _bundled("s004_ftftarsmc", 1.5, dt_control=0.002)
    d["reference"] = {"type": "hydrothermal_survey", "t_final": 1.2, "points": [
        [0.0, 126.0, 0.0, 35.0, 0.0], [0.4, 126.25, 0.02, 35.05, 0.05],
        [0.8, 126.75, 0.05, 35.1, 0.1], [1.2, 127.4, 0.1, 35.2, 0.15]]}
    per_run = {
        "reference.radius": lambda i: 8.0 + i,
        "reference.encircle_rate": lambda i: 0.12 + 0.01 * i,
        "reference.climb_rate": lambda i: 0.1 + 0.02 * i,
        "controller.beta_3": lambda i: [12.0 + i, 1.5, 52.5, 75.0, 36.0, 0.75],
        "controller.r_1": lambda i: 0.42 + 0.01 * i,
        "controller.r_2": lambda i: 1.4 + 0.01 * i,
        "controller.epsilon_1": lambda i: 0.01 + 0.001 * i,
        "controller.lambda_1": lambda i: 1.4 + 0.01 * i,
        "controller.lambda_2": lambda i: 5 / 7 + 0.01 * i,
        "controller.varpi": lambda i: 0.5 + 0.1 * i,
        "controller.mu_1": lambda i: 0.001 * (1 + i),
        "controller.mu_2": lambda i: 4.0 + i,
        "controller.k_5": lambda i: [0.02 * (1 + i)] * 6,
        "controller.k_A": lambda i: 0.1 + 0.01 * i,
        "controller.a_hat_0": lambda i: 1.0 + 0.1 * i,
        "controller.epsilon_2": lambda i: 1.1 + 0.01 * i,
        "observer.A": lambda i: [0.001 * (1 + i)] * 6,
        "observer.k": lambda i: 0.09 + 0.01 * i,
        "observer.eps0": lambda i: 1e-5 * (1 + i),
        "observer.R0": lambda i: 1.0 + 0.1 * i,
        "observer.R_max": lambda i: 2.0 + i,
        "observer.C4": lambda i: 3.0 + 0.1 * i,
        "observer.sig_delta": lambda i: 1e-3 * i,
        "actuators.faults.0.onset": lambda i: 0.1 + 0.1 * i,
        "actuators.faults.0.rate": lambda i: [20.0 + i, 10.0, 5.0, 5.0, 5.0, 15.0],
        "actuators.faults.0.offset": lambda i: [30.0, 30.0 - i, 30.0, 30.0, 30.0, 30.0],
        "environment.disturbances.0.amplitude": lambda i: [3.0 + 0.5 * i, 5.0, 4.0, 2.0, 4.0, 1.0],
    }
    return d, per_run


def _case_rnn_smc_smo_000(tmp_path):
    """Study 000: RNN model-inversion SMC (its own reference model, saturation-aware) with the
    sliding-mode observer, Gauss–Markov current (per-step reading), incipient fault."""
    d = _bundled("s000_rnn_smo", 2.0)
    d["observer"]["P"] = [[0.9760, -0.6078], [-0.6078, 1.1705]]
    per_run = {
        "reference.wx": lambda i: 0.5 + 0.02 * i,
        "controller.Lambda": lambda i: 5.0 + 0.1 * i,
        "controller.k": lambda i: 5.0 + 0.1 * i,
        "controller.lambda_W": lambda i: 0.5 + 0.05 * i,
        "controller.lambda_gamma": lambda i: 0.5 - 0.05 * i,
        "controller.lambda_h": lambda i: 5.0 + 0.5 * i,
        "controller.omega_n": lambda i: 3.0 + 0.02 * i,
        "controller.zeta": lambda i: 0.8 + 0.02 * i,
        "controller.h_leakage": lambda i: 0.01 * i,
        "observer.T2": lambda i: 1.2 + 0.02 * i,
        "observer.L1": lambda i: 3.7122 + 0.05 * i,
        "observer.rho": lambda i: [0.2 + 0.02 * i, 0.2, 0.2],
        "observer.P": lambda i: [[0.9760 + 0.02 * i, -0.6078], [-0.6078, 1.1705]],
        "observer.delta": lambda i: 0.001 * i,
        "actuators.faults.0.onset": lambda i: 0.2 + 0.2 * i,
        "actuators.faults.0.time_constant": lambda i: 1.0 + 0.5 * i,
        "environment.current.w_mean": lambda i: -1.5 + 0.1 * i,
        "seed": lambda i: i,
    }
    return d, per_run


_RNN_ISMC = {
    "controller.Lambda": lambda i: 5.0 + 0.2 * i,
    "controller.k": lambda i: 5.0 + 0.1 * i,
    "controller.reaching_exponent": lambda i: 5 / 7 + 0.01 * i,
    "controller.Gamma_W": lambda i: 0.5 + 0.05 * i,
    "controller.Gamma_alpha": lambda i: 0.5 - 0.05 * i,
    "controller.Gamma_h": lambda i: 150.0 + i,
    "controller.h_exponent": lambda i: 2.4 + 0.1 * i,
    "controller.phi": lambda i: 0.01 + 0.001 * i,
    "controller.K": lambda i: [6.0 + i, 3.0, 7.5],
    "controller.omega_n": lambda i: 3.0 + 0.1 * i,
    "controller.zeta": lambda i: 0.8 + 0.02 * i,
    "actuators.faults.0.onset": lambda i: 0.1 + 0.1 * i,
    "actuators.faults.0.magnitude": lambda i: 0.3 + 0.05 * i,
}


def _case_rnn_ismc_asmo_001(tmp_path):
    """Study 001: RNN integral SMC with the adaptive sliding-mode observer."""
    d = _bundled("s001_asmo", 1.0, dt_control=0.002)
    per_run = {
        **_RNN_ISMC,
        "observer.T2": lambda i: 1.0 + 0.05 * i,
        "observer.L1": lambda i: 2.5 + 0.1 * i,
        "observer.L2": lambda i: -0.222 + 0.01 * i,
        "observer.P1": lambda i: 1.1546 + 0.01 * i,
        "observer.rho1": lambda i: 4.6 + 0.1 * i,
        "observer.rho2": lambda i: 50.0 + i,
        "observer.kappa_alpha": lambda i: 20.5 + i,
        "observer.alpha_varpi": lambda i: [0.125, 0.125, 0.05 + 0.01 * i],
        "observer.vartheta": lambda i: 0.8 + 0.01 * i,
        "observer.delta": lambda i: 0.001 * i,
        "observer.adaptation_deadzone": lambda i: 0.001 * i,
    }
    return d, per_run


def _case_rnn_ismc_high_gain_001(tmp_path):
    """Study 001's first comparison design: the high-gain observer (and the known-bound robust term)."""
    d = _bundled("s001_hgo", 1.0, dt_control=0.002)
    per_run = {
        **_RNN_ISMC,
        "observer.L1": lambda i: [2.0 + 0.1 * i, 2.0, 10.0],
        "observer.L2": lambda i: [2.0, 2.0 + 0.1 * i, 10.0],
        "observer.eps_h": lambda i: 0.05 + 0.005 * i,
    }
    return d, per_run


def _case_rnn_ismc_terminal_smo_001(tmp_path):
    """Study 001's second comparison design: the terminal sliding-mode observer (boundary layer)."""
    d = _bundled("s001_tsmo", 1.0, dt_control=0.002)
    per_run = {
        **_RNN_ISMC,
        "observer.T2": lambda i: 1.0 + 0.05 * i,
        "observer.L1": lambda i: 2.5 + 0.1 * i,
        "observer.L2": lambda i: -0.222 + 0.01 * i,
        "observer.a": lambda i: 0.5 + 0.05 * i,
        "observer.b": lambda i: 2.5 + 0.1 * i,
        "observer.c": lambda i: 0.1 + 0.01 * i,
        "observer.boundary_layer": lambda i: 0.01 + 0.001 * i,
    }
    return d, per_run


CASES = [
    _case_sinusoid_environment_thruster_faults,
    _case_set_point_gauss_markov_plume,
    _case_measured_sensors_faults_low_pass_line_prefilter,
    _case_figure_eight_moving_average,
    _case_figure_eight_tangent_wavelet,
    _case_ntsmc_002,
    _case_ismc_mimo_eso_003,
    _case_pd_backward_difference_waypoints,
    _case_fixed_time_fteso_survey_004,
    _case_rnn_smc_smo_000,
    _case_rnn_ismc_asmo_001,
    _case_rnn_ismc_high_gain_001,
    _case_rnn_ismc_terminal_smo_001,
]


# ----------------------------------------------------------------------------- tests


def _check_stuck_thruster_holds_its_own_command(res):
    """Fault 2 (thruster 3, no value) starts at 0.2 + 0.15 i s and holds run i's command of that period."""
    k_on = _first_on(res.signals["thruster_faults_active"][:, :, 2])
    np.testing.assert_array_equal(k_on, np.round((0.2 + 0.15 * np.arange(6)) / 0.01).astype(int))
    held = np.array([res.u_applied[i, k, 3] for i, k in enumerate(k_on)])
    for i, k in enumerate(k_on):
        np.testing.assert_array_equal(res.u_applied[i, k:, 3], held[i])
        assert res.u_applied[i, k - 1, 3] != held[i] or res.u_applied[i, k - 2, 3] != held[i]  # it moved before
    assert len(set(held.tolist())) == 6


def _check_freeze_onsets_differ(res):
    """Fault 3 (v frozen at its last value) starts at 0.1 + 0.15 i s in run i."""
    k_on = _first_on(res.signals["sensor_faults_active"][:, :, 3])
    np.testing.assert_array_equal(k_on, np.round((0.1 + 0.15 * np.arange(7)) / 0.01).astype(int))


_CHECKS = {
    _case_sinusoid_environment_thruster_faults: _check_stuck_thruster_holds_its_own_command,
    _case_measured_sensors_faults_low_pass_line_prefilter: _check_freeze_onsets_differ,
}


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.__name__.removeprefix("_case_"))
def test_merged_batch_rows_equal_single_runs(case, tmp_path):
    base, per_run = case(tmp_path)
    B = 7 if case is _case_measured_sensors_faults_low_pass_line_prefilter else 6
    res = _assert_batch_equals_single_runs(_runs(base, per_run, B))
    assert (res.status == "ok").all()
    if case in _CHECKS:
        _CHECKS[case](res)


def test_a_batch_of_identical_runs_gives_identical_rows(tmp_path):
    # noise, a random current and the two stateful faults: all B rows are the one run
    base, _ = _case_measured_sensors_faults_low_pass_line_prefilter(tmp_path)
    base["environment"] = {"current": {"type": "gauss_markov", "mu": 3.0, "w_mean": -0.8, "w_variance": 0.5}}
    base["actuators"] = {"faults": [{"type": "stuck", "thrusters": [3], "onset": 0.5}]}
    base["timing"]["duration"] = 1.0
    scenarios = _runs(base, {}, 6)
    res = build_batch(scenarios).run()
    one = build(scenarios[0]).run()
    for name in _CORE:
        rows = getattr(res, name)
        for i in range(1, 6):
            np.testing.assert_array_equal(rows[i], rows[0], err_msg=name)
        _close(rows[0], getattr(one, name), name)
    for k, v in one.signals.items():
        _close(res.signals[k][3], v, k)
    for k, v in one.metrics.items():
        assert np.unique(np.asarray(res.metrics[k])).size == 1, k


def _one_fault(**fault) -> dict:
    d = _helix()
    d["actuators"] = {"faults": [{"type": "loss_of_effectiveness", "thrusters": [0], "magnitude": 0.3, "onset": 0.5, **fault}]}
    return d


def _scenario(data: dict, name: str):
    return scenario_from_text(yaml.safe_dump(data), name, check=False)


@pytest.mark.parametrize(
    "a, b, attribute",
    [
        ({"thrusters": [0]}, {"thrusters": [1]}, r"actuators\.faults\[0\]\.thrusters"),
        ({}, {"profile": "incipient", "time_constant": 1.0}, r"actuators\.faults\[0\]\.profile"),
    ],
    ids=["thruster indices", "fault profile"],
)
def test_runs_that_differ_in_structure_are_not_batchable(a, b, attribute):
    with pytest.raises(NotBatchable, match=rf"^{attribute}\b.*differs between runs"):
        build_batch([_scenario(_one_fault(**a), "a"), _scenario(_one_fault(**b), "b")])


def test_runs_that_differ_in_a_sensor_rate_are_not_batchable():
    def with_rate(rate):
        d = _helix()
        d["sensors"] = {"suite": [{"kind": "position"}, {"kind": "dvl", "white_sigma": 0.01, "rate": rate}]}
        return d

    build_batch([_scenario(with_rate(10.0), "a"), _scenario(with_rate(10.0), "b")])  # equal rates merge
    with pytest.raises(NotBatchable, match=r"^sensors\.suite\[1\]\.rate: differs between runs"):
        build_batch([_scenario(with_rate(10.0), "a"), _scenario(with_rate(20.0), "b")])


def test_simulate_takes_a_list_of_scenarios_as_one_batch():
    from auvftc import simulate

    scs = [_scenario(_one_fault(magnitude=m), f"m{m}") for m in (0.1, 0.5, 0.9)]
    res = simulate(scs)
    assert res.status.shape == (3,) and res.eta.shape[0] == 3
    energy = np.asarray(res.metrics["energy"])
    assert len(set(energy.tolist())) == 3  # the fault sizes differ, so do the runs
    for i, sc in enumerate(scs):
        np.testing.assert_allclose(res.eta[i], simulate(sc).eta, rtol=1e-12, atol=1e-12)



def test_parameters_not_declared_per_run_fix_the_structure():
    """An observer parameter its class does not declare PerRun (the SMO's ε_o, a design
    parameter of its LMI) cannot differ within a batch: the batch is refused naming the
    key, never built from run 0's value."""
    d = _bundled("s000_rnn_smo", 0.05)
    d["actuators"]["faults"] = []
    scs = _runs(d, {"observer.eps_o": lambda i: 1.0 + 0.1 * i}, B=2)
    with pytest.raises(NotBatchable, match=r"^observer\.eps_o: differs between runs .*SlidingModeObserver needs one eps_o"):
        build_batch(scs)
