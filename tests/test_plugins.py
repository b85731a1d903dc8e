"""Components from other packages through the `auvftc.components` entry-point group.

The README's "Benchmark your own method" section is copied into a fresh folder, installed
with pip (into a target folder, not into the test environment) and used through the CLI:
`list components`, `run`, and a batched `campaign run` (one batch of 8 runs per method);
a batch of runs of the plug-in equals the same runs one by one. Broken plug-ins (missing a
contract piece, failing to import, taking a used name) are refused with the reason named.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

from auvftc.scenario import registry
from auvftc.scenario.registry import PLUGIN_ERRORS, REGISTRIES, ContractError, check_contract, load_plugins

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "my_controller"


def _readme_block(marker: str, lang: str) -> str:
    text = (ROOT / "README.md").read_text()
    m = re.search(rf"<!-- example: {re.escape(marker)} -->\n```{lang}\n(.*?)\n```", text, re.S)
    assert m, f"README has no block for {marker}"
    return m.group(1) + "\n"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The README's example package written into a fresh folder and pip-installed into a target dir."""
    src = tmp_path_factory.mktemp("pkg")
    (src / "super_twisting.py").write_text(_readme_block("super_twisting.py", "python"))
    (src / "pyproject.toml").write_text(_readme_block("pyproject.toml", "toml"))
    target = tmp_path_factory.mktemp("site")
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(target), str(src)],
        capture_output=True, text=True, timeout=600,
    )
    if proc.returncode != 0:
        pytest.skip(f"pip could not build the example package here: {proc.stderr.strip().splitlines()[-1:]}")
    work = tmp_path_factory.mktemp("work")
    for name in ("super_twisting_bluerov2.yaml", "campaign.yaml"):
        shutil.copy(EXAMPLE / name, work / name)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(target), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
    return work, env


def _cli(args, cwd, env, timeout=600):
    exe = shutil.which("auvftc")
    cmd = [exe, *args] if exe else [sys.executable, "-m", "auvftc.cli", *args]
    return subprocess.run(cmd, cwd=cwd, env=dict(env, COLUMNS="200"), capture_output=True, text=True, timeout=timeout)


def test_readme_example_is_the_shipped_example():
    assert _readme_block("super_twisting.py", "python") == (EXAMPLE / "super_twisting.py").read_text()
    assert _readme_block("pyproject.toml", "toml") == (EXAMPLE / "pyproject.toml").read_text()
    assert len((EXAMPLE / "super_twisting.py").read_text().splitlines()) <= 60


def test_plugin_listed_with_its_parameters(installed):
    work, env = installed
    p = _cli(["list", "components", "controller"], work, env)
    assert p.returncode == 0, p.stderr
    assert re.search(r"super_twisting\s.*auvftc-super-twisting", p.stdout)
    p = _cli(["list", "components", "controller.super_twisting", "--params"], work, env)
    assert p.returncode == 0, p.stderr
    for row in (r"lam .*1/s", r"k1 ", r"k2 "):
        assert re.search(row, p.stdout), (row, p.stdout)
    assert "plug-in not registered" not in p.stderr


def test_plugin_runs_through_cli_and_batched_campaign(installed):
    work, env = installed
    p = _cli(["run", "super_twisting_bluerov2.yaml", "--out", "out"], work, env)
    assert p.returncode == 0, p.stdout + p.stderr
    metrics = json.loads((work / "out" / "super_twisting_bluerov2.metrics.json").read_text())
    assert metrics["rms_x"] < 0.05  # it tracks the helix through the fault
    p = _cli(["campaign", "run", "campaign.yaml", "--out", "camp"], work, env)
    assert p.returncode == 0, p.stdout + p.stderr
    import pandas as pd

    rows = pd.concat([pd.read_parquet(f) for f in sorted((work / "camp").glob("**/*.parquet"))])
    assert sorted(rows["method"].unique()) == ["pid", "super_twisting"]
    assert (rows.groupby("method").size() == 8).all()
    assert (rows["status"] == "ok").all()


def test_plugin_batch_equals_single_runs(installed):
    work, env = installed
    script = textwrap.dedent(
        """
        import numpy as np, yaml
        from auvftc import simulate
        from auvftc.scenario import scenario_from_text
        base = yaml.safe_load(open("super_twisting_bluerov2.yaml"))
        scs = []
        for i, (k1, onset, speed) in enumerate([(5.0, 15.0, 0.2), (3.0, 12.0, 0.0), (6.0, 18.0, 0.35)]):
            d = dict(base, seed=i, name=f"st{i}")
            d["timing"] = dict(base["timing"], duration=20.0)
            d["controller"] = dict(base["controller"], k1=k1)
            d["actuators"] = {"saturation": True, "faults": [dict(base["actuators"]["faults"][0], onset=onset)]}
            d["environment"] = {"current": dict(base["environment"]["current"], speed=speed)}
            scs.append(scenario_from_text(yaml.safe_dump(d)))
        batch = simulate(scs)
        worst = 0.0
        for i, sc in enumerate(scs):
            one = simulate(sc)
            for name in ("eta", "nu", "u_cmd", "u_applied"):
                a, b = getattr(batch, name)[i], getattr(one, name)
                worst = max(worst, float(np.max(np.abs(a - b) / (1.0 + np.abs(b)))))
            assert batch.metrics["rms_x"][i] == one.metrics["rms_x"] or abs(batch.metrics["rms_x"][i] - one.metrics["rms_x"]) < 1e-12
        print("worst", worst)
        assert worst < 1e-10, worst
        """
    )
    p = subprocess.run([sys.executable, "-c", script], cwd=work, env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr


# --------------------------------------------------------------------------- broken plug-ins


@pytest.fixture
def plugin_module(tmp_path, monkeypatch):
    (tmp_path / "fake_plugin.py").write_text(
        textwrap.dedent(
            """
            class NoStep:
                '''A controller without step().'''
                def __init__(self, vehicle, k: float = 1.0):
                    pass
                def reset(self, t0, feedback, ref):
                    pass
                @property
                def diagnostics(self):
                    return {}

            class Fine(NoStep):
                '''A controller meeting the contract.'''
                context = ("vehicle",)
                def step(self, t, feedback, ref):
                    return None

            class Undeclared(Fine):
                '''Takes the vehicle without declaring it.'''
                context = ()

            class BadObserver:
                '''An observer declaring an impossible measurement.'''
                measures = "sonar"
                def reset(self, t0, y0): pass
                def update(self, t, y, u): pass
                @property
                def diagnostics(self): return {}
            """
        )
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    yield
    for name in ("fake_fine",):
        REGISTRIES["controller"]._entries.pop(name, None)
    for key in list(PLUGIN_ERRORS):
        if key.startswith(("controller.fake", "controller.pd", "widget.", "controller.broken", "vehicle.fake", "observer.fake")):
            PLUGIN_ERRORS.pop(key)
    registry.PLUGIN_VEHICLES.pop("fake_rov", None)


def _ep(name, value):
    return EntryPoint(name=name, value=value, group=registry.ENTRY_POINT_GROUP)


def test_contract_violation_is_refused_naming_class_and_piece(plugin_module):
    with pytest.raises(ContractError, match=r"controller NoStep does not meet the controller contract: missing step"):
        import fake_plugin

        check_contract("controller", fake_plugin.NoStep)
    load_plugins([
        _ep("controller.fake_nostep", "fake_plugin:NoStep"),
        _ep("controller.fake_fine", "fake_plugin:Fine"),
        _ep("controller.pd", "fake_plugin:Fine"),
        _ep("widget.fake", "fake_plugin:Fine"),
        _ep("controller.broken", "no_such_module_xyz:Thing"),
        _ep("vehicle.fake_rov", "fake_plugin:Fine"),
        _ep("controller.fake_undeclared", "fake_plugin:Undeclared"),
        _ep("observer.fake_bad", "fake_plugin:BadObserver"),
    ])
    assert "fake_fine" in REGISTRIES["controller"]
    assert "fake_nostep" not in REGISTRIES["controller"]
    assert "missing step" in PLUGIN_ERRORS["controller.fake_nostep"]
    assert "already registered" in PLUGIN_ERRORS["controller.pd"]
    assert REGISTRIES["controller"].entry("pd").origin == "auvftc"
    assert "kind one of" in PLUGIN_ERRORS["widget.fake"]
    assert "ModuleNotFoundError" in PLUGIN_ERRORS["controller.broken"]
    assert "vehicle YAML file" in PLUGIN_ERRORS["vehicle.fake_rov"]
    assert "required parameter 'vehicle' is a build-context name" in PLUGIN_ERRORS["controller.fake_undeclared"]
    assert "measures must be one of 'pose', 'state', got 'sonar'" in PLUGIN_ERRORS["observer.fake_bad"]
    assert REGISTRIES["controller"].entry("fake_fine").context == ("vehicle",)


def test_scenario_naming_a_refused_plugin_says_why(plugin_module, tmp_path):
    from auvftc.scenario import ScenarioError, load_scenario

    load_plugins([_ep("controller.fake_nostep", "fake_plugin:NoStep")])
    text = (ROOT / "src/auvftc/scenario/bundled/pd_bluerov2_helix.yaml").read_text()
    text = re.sub(r"controller:\n  type: pd\n(  .*\n)+", "controller:\n  type: fake_nostep\n", text)
    f = tmp_path / "s.yaml"
    f.write_text(text)
    with pytest.raises(ScenarioError, match=r"controller type 'fake_nostep' is not available: .*missing step"):
        load_scenario(str(f))
