"""A campaign batch is one simulation along the batch axis: its rows are those of single runs."""

import numpy as np
import pytest
import yaml

from auvftc.campaign.runner import run_batch
from auvftc.campaign.spec import load_campaign
from auvftc.scenario import scenario_from_text
from auvftc.scenario.batch import build_batch
from auvftc.scenario.build import build

SCEN = """\
name: cdiv
vehicle: pool_robot_60kg
initial: {eta: [0.2, -0.1, 0.0, 0.0, 0.0, 0.1]}
timing: {duration: 4.0, dt_control: 0.05}
reference: {type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
controller: {type: pd, kp: 40.0, kd: 120.0}
actuators:
  saturation: false
  faults:
    - {type: loss_of_effectiveness, thrusters: [0], magnitude: 0.2, onset: 1.0}
environment:
  current: {type: gauss_markov, mu: 3.0, w_mean: -0.3, w_variance: 0.1}
sensors:
  suite: [{kind: position}, {kind: attitude}, {kind: dvl, white_sigma: 0.01}, {kind: gyro, white_sigma: 0.01}]
feedback: measured
seed: 3
"""


def _scenario(i, **over):
    data = yaml.safe_load(SCEN)
    data["seed"] = 10 + i
    for key, value in over.items():
        section, name = key.split(".")
        data[section][name] = value
    return scenario_from_text(yaml.safe_dump(data), f"run{i}")


def test_one_diverging_run_is_masked_and_the_others_equal_their_single_runs():
    # run 2's derivative gain is far too high for the 0.05 s sample period (kd·dt/m ≫ 2):
    # the sampled velocity feedback overshoots every period and the speed grows without bound
    kds = [120.0, 80.0, 2.0e4, 150.0, 100.0, 60.0]
    scs = [_scenario(i, **{"controller.kd": kd}) for i, kd in enumerate(kds)]
    res = build_batch(scs).run()
    assert res.status.tolist() == ["ok", "ok", "diverged", "ok", "ok", "ok"]
    assert "diverged at t =" in res.reason[2] and 0.0 < res.t_diverged[2] < 4.0
    assert not res.valid[2, -1] and res.valid[[0, 1, 3, 4, 5]].all()
    for i, sc in enumerate(scs):
        one = build(sc).run()
        assert str(one.status) == res.status[i]
        if i == 2:
            assert float(one.t_diverged) == pytest.approx(res.t_diverged[2], abs=1e-12)
            continue
        for name in ("eta", "nu", "u_cmd", "u_applied"):
            np.testing.assert_allclose(getattr(res, name)[i], getattr(one, name), rtol=1e-10, atol=1e-12)
        for k, v in one.metrics.items():
            if k != "status":
                np.testing.assert_allclose(res.metrics[k][i], v, rtol=1e-10, atol=1e-12, err_msg=k)


CAMP = """\
name: crows
base: {base}
methods:
  soft: {{}}
  stiff: {{controller: {{kp: 90.0}}}}
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.9)
  actuators.faults[0].onset: uniform(0.5, 2.5)
  environment.current.w_mean: normal(-0.3, 0.1)
  controller.kd: uniform(60.0, 200.0)
runs: 7
seed: 5
batch_size: 7
"""


def test_campaign_rows_equal_the_metrics_of_single_runs(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text(SCEN)
    spec = tmp_path / "camp.yaml"
    spec.write_text(CAMP.format(base=base))
    camp = load_campaign(spec)
    rows, _ = run_batch(camp, list(range(7)))
    assert len(rows) == 14 and (rows["status"] == "ok").all()
    assert rows["p_controller.kd"].nunique() == 7  # the runs really differ
    for _, row in rows.iterrows():
        sc = scenario_from_text(yaml.safe_dump(camp.scenario_data(row["method"], int(row["run"]))), "single")
        one = build(sc).run()
        for k, v in one.metrics.items():
            if k != "status":
                assert row[f"m_{k}"] == pytest.approx(float(v), rel=1e-10, abs=1e-12, nan_ok=True), k


def test_time_series_are_stored_per_batch_with_the_run_indices(tmp_path):
    import xarray as xr

    from auvftc.campaign.runner import run_campaign

    base = tmp_path / "base.yaml"
    base.write_text(SCEN)
    spec = tmp_path / "camp.yaml"
    spec.write_text(CAMP.format(base=base).replace("runs: 7", "runs: 5").replace("batch_size: 7", "batch_size: 3") + "timeseries: true\n")
    run_campaign(spec, tmp_path / "out", workers=1)
    files = sorted((tmp_path / "out" / "timeseries").glob("*.nc"))
    assert [f.name for f in files] == ["batch-00000-soft.nc", "batch-00000-stiff.nc", "batch-00001-soft.nc", "batch-00001-stiff.nc"]
    camp = load_campaign(spec)
    with xr.open_dataset(files[2]) as ds:
        assert ds["run"].values.tolist() == [3, 4]
        assert ds["eta"].dims == ("run", "time", "dof") and "diag_s" not in ds  # PD logs no sliding surface
        one = build(scenario_from_text(yaml.safe_dump(camp.scenario_data("soft", 4)), "single")).run()
        np.testing.assert_allclose(ds["eta"].sel(run=4).values, one.eta, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(ds["u_applied"].sel(run=4).values, one.u_applied, rtol=1e-10, atol=1e-12)


def test_metrics_record_keeps_the_metrics_and_drops_the_other_logs():
    scs = [_scenario(i, **{"controller.kd": 100.0 + 10 * i}) for i in range(3)]
    full = build_batch(scs).run()
    lean = build_batch(scs).run(record="metrics")
    assert {"y", "sensor_faults_active", "thruster_faults_active"} <= set(full.signals)
    assert not {"y", "y_filtered", "sensor_faults_active", "thruster_faults_active"} & set(lean.signals)
    assert lean.diagnostics == {} and full.diagnostics
    assert lean.nu is None and lean.eta_dot_ref is None and "v_c" not in lean.signals  # no observer: not needed
    with pytest.raises(ValueError, match="record='metrics'"):
        lean.to_xarray()
    for k, v in full.metrics.items():
        if k != "status":
            np.testing.assert_array_equal(lean.metrics[k], v, err_msg=k)
    with pytest.raises(ValueError, match="^record: must be"):
        build_batch(scs).run(record="some")


def test_metrics_record_with_an_observer_keeps_the_estimation_metrics():
    from auvftc.scenario import load_scenario

    d = yaml.safe_load(load_scenario("s003_ismc").text)
    d["timing"]["duration"] = 3.0
    d["metrics"] = {"t_start": 0.0, "estimation_early": 1.5}
    d["environment"]["disturbances"][0]["start"] = 1.0
    scs = []
    for i, mass in enumerate((0.05, 0.15)):  # per-run plants: the estimation truth is computed run by run
        d["vehicle"]["uncertainty"]["mass"] = mass
        d["seed"] = i
        scs.append(scenario_from_text(yaml.safe_dump(d), f"ismc{i}"))
    full = build_batch(scs).run()
    lean = build_batch(scs).run(record="metrics")
    est = [k for k in full.metrics if k.startswith("est_")]
    assert len(est) >= 10 and lean.nu is not None and "v_c" in lean.signals
    for k, v in full.metrics.items():
        if k != "status":
            np.testing.assert_array_equal(lean.metrics[k], v, err_msg=k)
