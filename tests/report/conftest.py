"""A two-method fake study (PD with a soft and a stiff gain on the pool robot) that runs in seconds."""

import pytest

from auvftc.report import robustness as rb
from auvftc.report.studies import STUDIES, Case, Row, Study

SCEN = """\
name: {name}
vehicle: pool_robot_60kg
initial: {{eta: [0.2, 0.0, 0.0, 0.0, 0.0, 0.0]}}
timing: {{duration: 6.0, dt_control: 0.05}}
reference: {{type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}}
controller: {{type: pd, kp: {kp}, kd: 120.0}}
sensors:
  suite:
    - {{kind: position, white_sigma: 0.002}}
    - {{kind: attitude, white_sigma: 0.001}}
    - {{kind: dvl, white_sigma: 0.002}}
    - {{kind: gyro, white_sigma: 0.001}}
feedback: measured
"""


def write_scenario(folder, name, kp):
    p = folder / f"{name}.yaml"
    p.write_text(SCEN.format(name=name, kp=kp))
    return str(p)


@pytest.fixture
def fake_study(tmp_path, monkeypatch):
    paths = {name: write_scenario(tmp_path, name, kp) for name, kp in (("soft", 20.0), ("stiff", 200.0))}
    st = Study(
        key="zz",
        title="fake",
        note="none",
        proposed="stiff",
        cases=(Case("case", {"stiff": paths["stiff"], "soft": paths["soft"]},
                    (Row("rms_x", "RMS X (m)", paper={"stiff": 0.01, "soft": 0.02}),
                     Row("energy", "energy", order=("soft", "stiff")))),),
        reconstructions=("none",),
    )
    monkeypatch.setitem(STUDIES, "zz", st)
    # a choice that makes the stiff method the softest: the paper's RMS ordering must then fail
    rob = rb.StudyRobustness(
        study="zz", randomness="sensor noise", runs=3, quick_runs=2, seed=7, quick_duration=3.0,
        choices=(rb.Choice("stiff kp = 5", "test", set={"controller.kp": 5.0}, methods=("stiff",)),),
        headline="stiff beats soft",
    )
    monkeypatch.setitem(rb.ROBUSTNESS, "zz", rob)
    return st
