"""Result.to_xarray / result.nc follow the CF conventions; Result.plot labels its axes with units."""

import math

import numpy as np
import pytest
import xarray as xr

from auvftc import load_scenario, simulate
from auvftc.units import metric_unit, series_metadata


@pytest.fixture(scope="module")
def observer_run():
    # 6-DOF pool robot, MIMO-ESO observer, noisy sensors, a disturbance pulse: every series group
    sc = load_scenario("s003_ismc").with_({"timing.duration": 12.0, "environment.disturbances[0].start": 5.0})
    return simulate(sc)


@pytest.fixture(scope="module")
def planar_run():
    # ODIN horizontal plane (x, y, psi), 4 thrusters, sliding-mode observer, a thruster fault
    sc = load_scenario("s000_rnn_smo").with_({"timing.duration": 22.0})
    return simulate(sc)


def _unit_list(da):
    return [u.strip() for u in da.attrs["units"].split(",")]


def test_every_data_variable_has_long_name_and_known_units(observer_run):
    ds = observer_run.to_xarray()
    for name, da in ds.data_vars.items():
        assert da.attrs.get("long_name"), name
        if name.startswith("diag_") and name != "diag_tau_desired":
            continue  # controller internals: units documented per component, said so in `comment`
        if name in ("status", "reason"):
            continue
        assert "units" in da.attrs or "comment" in da.attrs, name
    assert ds["time"].attrs["units"] == "s"
    assert ds["u_cmd"].attrs["units"] == "N" and ds["u_applied"].dims[-1] == "thruster"
    assert ds["t_diverged"].attrs["units"] == "s"


def test_dof_coordinate_names_every_per_dof_series_including_estimates(observer_run):
    ds = observer_run.to_xarray()
    assert list(ds["dof"].values) == ["x", "y", "z", "phi", "theta", "psi"]
    for name in ("eta", "nu", "eta_ref", "tau", "est_eta", "est_eta_dot", "est_disturbance", "est_output_error",
                 "sig_eta_dot", "sig_lumped_acceleration", "diag_tau_desired"):
        assert ds[name].dims[-1] == "dof", (name, ds[name].dims)
    assert not [d for d in ds.dims if d.startswith("est_")], ds.dims  # no anonymous estimate dimensions
    # selecting by name gives the same numbers as indexing the Result
    np.testing.assert_array_equal(ds["est_eta_dot"].sel(dof="psi").values, observer_run.estimates["eta_dot"][:, 5])
    # per-entry units follow the coordinate: metres / radians, m/s / rad/s, N / N m, m/s² / rad/s²
    assert _unit_list(ds["eta"]) == ["m"] * 3 + ["rad"] * 3
    assert _unit_list(ds["est_eta_dot"]) == ["m s-1"] * 3 + ["rad s-1"] * 3
    assert _unit_list(ds["tau"]) == ["N"] * 3 + ["N m"] * 3
    assert _unit_list(ds["est_disturbance"]) == ["m s-2"] * 3 + ["rad s-2"] * 3
    # the measurement [η, ν] has its own 12-name coordinate
    assert ds["sig_y"].dims[-1] == "state" and list(ds["state"].values)[6:] == ["u", "v", "w", "p", "q", "r"]
    assert _unit_list(ds["sig_y"])[9:] == ["rad s-1"] * 3
    assert ds["sig_v_c"].dims[-1] == "axis" and list(ds["axis"].values) == ["north", "east", "down"]


def test_planar_vehicle_estimates_on_active_dofs(planar_run):
    ds = planar_run.to_xarray()
    assert list(ds["dof_active"].values) == ["x", "y", "psi"]
    assert ds["est_output_error"].dims[-1] == "dof_active"
    assert _unit_list(ds["est_output_error"]) == ["m", "m", "rad"]
    assert list(ds["thruster"].values) == list(planar_run.thruster_names) and ds["thruster"].size == 4
    assert ds["sig_v_c"].dims[-1] == "axis"  # 3 wide like the active DOFs, but an earth-frame vector
    assert ds["sig_thruster_faults_active"].attrs["flag_meanings"] == "inactive active"


def test_global_attributes_survive_the_netcdf_file(observer_run, tmp_path):
    p = observer_run.save(tmp_path / "r.nc")
    with xr.open_dataset(p) as ds:
        a = ds.attrs
        assert a["Conventions"].startswith("CF-")
        assert a["scenario"] == "s003_ismc" and int(a["seed"]) == 3
        import auvftc

        assert a["auvftc_version"] == auvftc.__version__ and auvftc.__version__ in a["source"]
        assert "history" in a and a["history"][:4].isdigit()
        assert "git_commit" not in a or len(a["git_commit"].split("-")[0]) == 40
        assert ds["eta"].attrs["units"] == "m, m, m, rad, rad, rad"
        assert ds["est_eta"].dims[-1] == "dof" and list(ds["dof"].values)[3] == "phi"
        assert "timing:" in a["scenario_yaml"] and "duration: 12.0" in a["scenario_yaml"]


def test_generalised_force_actuators_have_moment_units():
    dim, attrs = series_metadata("core", "u_cmd", 6, active_dofs=list("xyz") + ["phi", "theta", "psi"],
                                 thruster_names=("X", "Y", "Z", "K", "M", "N"), generalized_thrusters=True)
    assert dim == "thruster" and attrs["units"] == "N, N, N, N m, N m, N m"
    _, attrs = series_metadata("diag", "gamma_hat", 6, active_dofs=["x"], thruster_names=("T1",))
    assert "units" not in attrs and "comment" in attrs  # unknown internals never get a guessed unit


def test_metric_units_and_degree_factors():
    assert metric_unit("rms_x") == ("m", 1.0)
    assert metric_unit("rms_psi") == ("rad", 1.0)
    unit, f = metric_unit("rms_psi", degrees=True)
    assert unit == "deg" and f == pytest.approx(180 / math.pi)
    unit, f = metric_unit("ise_theta", degrees=True)  # squared error: the factor squares
    assert unit == "deg² s" and f == pytest.approx((180 / math.pi) ** 2)
    assert metric_unit("itae_z")[0] == "m s²" and metric_unit("settling_all") == ("s", 1.0)
    assert metric_unit("energy")[0] == "N² s" and metric_unit("no_such_metric") == ("", 1.0)


def test_plot_axes_carry_units(observer_run):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = observer_run.plot("pose", degrees=True)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels[0] == "x (m)" and labels[-1] == "psi (deg)" and fig.axes[-1].get_xlabel() == "time (s)"
    # degrees scale the plotted angle by 180/π and leave positions alone
    y = fig.axes[-1].get_lines()[1].get_ydata()
    np.testing.assert_allclose(y, np.degrees(observer_run.eta[:, 5]))
    plt.close(fig)
    fig = observer_run.plot("path")
    assert fig.axes[0].get_aspect() == 1.0 and "(m)" in fig.axes[0].get_xlabel()
    plt.close(fig)
    for kind in observer_run.PLOTS:
        fig = observer_run.plot(kind)
        assert all(ax.get_ylabel() for ax in fig.axes if ax.has_data()), kind
        plt.close(fig)
    with pytest.raises(ValueError, match="kind must be one of"):
        observer_run.plot("nope")
