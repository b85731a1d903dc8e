"""Tests for auvftc.references.HydrothermalSurvey: the [004] TAG survey
reference: spline approach through the 38-point table, then the
encircle of the vent."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from auvftc.references import (
    HYDROTHERMAL_SURVEY_POINTS,
    HydrothermalSurvey,
    Reference,
    RefSample,
)

REF = HydrothermalSurvey()
TABLE = np.array(HYDROTHERMAL_SURVEY_POINTS)
T_KNOTS = TABLE[:, 0]
T38, TF = 120.0, 200.0
VENT = np.array([210.54724, 19.00057])  # seed: x_c = 210,547.24 mm, y_c = 19,000.57 mm


def assert_fd_consistent(ref, t, h=1e-5, tol=1e-6):
    """Analytic eta_dot / eta_ddot against central differences of eta / eta_dot."""
    s, sp, sm = ref(t), ref(t + h), ref(t - h)
    fd1 = (sp.eta - sm.eta) / (2 * h)
    fd2 = (sp.eta_dot - sm.eta_dot) / (2 * h)
    np.testing.assert_allclose(s.eta_dot, fd1, rtol=0, atol=tol * (1 + np.max(np.abs(s.eta_dot))))
    np.testing.assert_allclose(s.eta_ddot, fd2, rtol=0, atol=tol * (1 + np.max(np.abs(s.eta_ddot))))


def dense(t0, t1, dt):
    ts = np.arange(t0, t1, dt)
    samples = [REF(t) for t in ts]
    return ts, np.array([s.eta for s in samples]), np.array([s.eta_dot for s in samples]), \
        np.array([s.eta_ddot for s in samples])


# --------------------------------------------------------------------------
# protocol, table, timing
# --------------------------------------------------------------------------


def test_is_a_reference_with_six_dof_samples():
    assert isinstance(REF, Reference)
    for t in (-1.0, 0.0, 50.0, T38, 150.0, 250.0):
        s = REF(t)
        assert isinstance(s, RefSample)
        for a in s:
            assert isinstance(a, np.ndarray) and a.shape == (6,) and np.all(np.isfinite(a))
        # roll and pitch are zero, (84) and (86)
        assert np.all(s.eta[3:5] == 0) and np.all(s.eta_dot[3:5] == 0) and np.all(s.eta_ddot[3:5] == 0)


def test_returned_arrays_are_not_internal_state():
    for t in (-1.0, 60.0, 150.0):
        s = REF(t)
        s.eta[:] = 99.0
        assert np.all(REF(t).eta != 99.0)


def test_table_is_the_note_table():
    assert TABLE.shape == (38, 5)
    np.testing.assert_array_equal(TABLE[0], [0.0, 125.623, 0.0, 35.729, 0.0])  # seed P_1
    np.testing.assert_array_equal(TABLE[-1], [120.0, 210.54724, 9.00057, 60.3737, 1.570796])  # seed P_335
    assert np.all(np.diff(TABLE[:, 0]) > 0) and np.all(np.diff(TABLE[:, 1]) > 0)


def test_timing():
    # : approach on [0, 120] s, encircle on [120, 200] s, two laps, rising 8 m
    assert REF.t_encircle == T38
    assert REF.t_final == TF and REF.duration == TF
    assert REF.laps == pytest.approx(2.0, abs=1e-12)
    s0, s1 = REF(T38), REF(TF)
    assert s1.eta[2] - s0.eta[2] == pytest.approx(8.0, abs=1e-9)
    assert s1.eta[5] - s0.eta[5] == pytest.approx(4 * math.pi, abs=1e-9)
    np.testing.assert_allclose(s1.eta[:2], s0.eta[:2], atol=1e-9)  # back at P_38 after two laps


@pytest.mark.parametrize("j", range(38))
def test_passes_through_table_points_at_their_times(j):
    # the table is the spline data, so the path reproduces it to round-off;
    # the note's own precision is the table rounding (5e-6 m in X, Y; 5e-5 m in Z; 5e-7 rad)
    t, X, Y, Z, W = TABLE[j]
    eta = REF(t).eta
    np.testing.assert_allclose(eta[[0, 1, 2, 5]], [X, Y, Z, W], rtol=0, atol=1e-9)


def test_note_regression_values():
    #  "Regression values [recon, computed]", to the printed digits
    for t, (x, y, z, psi) in {
        60.0: (163.63260, 4.27350, 44.24572, 0.0564216),
        100.0: (189.70237, 6.59499, 52.80204, 1.2555510),
    }.items():
        eta = REF(t).eta
        assert eta[0] == pytest.approx(x, abs=5e-6)
        assert eta[1] == pytest.approx(y, abs=5e-6)
        assert eta[2] == pytest.approx(z, abs=5e-6)
        assert eta[5] == pytest.approx(psi, abs=5e-8)


def test_note_extrema_on_the_approach():
    # : x strictly increasing; max x' = 1.585; max |x''| = 0.609; max |z'| = 0.653;
    # max |z''| = 0.450; max |psi'| = pi/20 (at T_38); max |psi''| = 0.047
    ts, eta, eta_dot, eta_ddot = dense(0.0, T38, 0.005)
    assert np.all(np.diff(eta[:, 0]) > 0)
    assert np.all(eta_dot[1:, 0] > 0)
    assert eta_dot[:, 0].max() == pytest.approx(1.585, abs=5e-4)
    assert np.abs(eta_ddot[:, 0]).max() == pytest.approx(0.609, abs=5e-4)
    assert np.abs(eta_dot[:, 2]).max() == pytest.approx(0.653, abs=5e-4)
    assert np.abs(eta_ddot[:, 2]).max() == pytest.approx(0.450, abs=5e-4)
    assert np.abs(eta_ddot[:, 5]).max() == pytest.approx(0.047, abs=5e-4)
    assert np.abs(eta_dot[:, 5]).max() <= math.pi / 20 + 1e-9
    assert REF(T38 - 1e-9).eta_dot[5] == pytest.approx(math.pi / 20, abs=1e-8)


def test_y_and_z_are_splines_in_x():
    # (82): the path's y and z depend on t only through x_d(t), so two instants with the
    # same x would give the same y, z; check dy/dt = (dy/dx) dx/dt with dy/dx from the
    # geometric path (finite difference in x along the path, at fixed t)
    for t in (10.0, 57.0, 90.0):
        s = REF(t)
        ratio = s.eta_dot[1:3] / s.eta_dot[0]
        ds, dsm = REF(t + 1e-4), REF(t - 1e-4)
        slope = (ds.eta[1:3] - dsm.eta[1:3]) / (ds.eta[0] - dsm.eta[0])
        np.testing.assert_allclose(ratio, slope, rtol=1e-6, atol=1e-9)


# --------------------------------------------------------------------------
# analytic derivatives
# --------------------------------------------------------------------------


@given(t=st.floats(1e-3, T38 - 1e-3))
@settings(max_examples=150, deadline=None)
def test_approach_derivatives_fd(t):
    assume(np.min(np.abs(T_KNOTS - t)) > 1e-3)  # the third derivative jumps at the knots
    assert_fd_consistent(REF, t)


@given(t=st.floats(T38 + 1e-3, TF + 20.0))
@settings(max_examples=100, deadline=None)
def test_encircle_derivatives_fd(t):
    assert_fd_consistent(REF, t)


def test_derivatives_fd_before_start():
    assert_fd_consistent(REF, -3.0)
    s = REF(-3.0)
    np.testing.assert_array_equal(s.eta, [125.623, 0.0, 35.729, 0.0, 0.0, 0.0])
    assert np.all(s.eta_dot == 0) and np.all(s.eta_ddot == 0)


# --------------------------------------------------------------------------
# encircle geometry
# --------------------------------------------------------------------------


def test_encircle_radius_speed_and_heading():
    #  reconstruction of (86)-(87): radius 10 m around the vent, tangential speed
    # pi/2 = 1.571 m/s, z = 60.3737 + 0.1 tau, nose on the vent
    np.testing.assert_allclose(REF.vent_xy, VENT, rtol=0, atol=1e-12)
    ts, eta, eta_dot, eta_ddot = dense(T38, TF + 1e-9, 0.05)
    d = eta[:, :2] - VENT
    np.testing.assert_allclose(np.hypot(d[:, 0], d[:, 1]), 10.0, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.hypot(eta_dot[:, 0], eta_dot[:, 1]), math.pi / 2, rtol=0, atol=1e-12)
    assert math.pi / 2 == pytest.approx(1.571, abs=5e-4)
    # centripetal acceleration v^2 / r towards the vent
    np.testing.assert_allclose(np.hypot(eta_ddot[:, 0], eta_ddot[:, 1]), (math.pi / 2) ** 2 / 10, atol=1e-12)
    np.testing.assert_allclose(np.sum(eta_ddot[:, :2] * d, axis=1), -(math.pi / 2) ** 2, atol=1e-9)
    # velocity tangent to the circle
    np.testing.assert_allclose(np.sum(eta_dot[:, :2] * d, axis=1), 0.0, atol=1e-9)
    np.testing.assert_allclose(eta[:, 2], 60.3737 + 0.1 * (ts - T38), atol=1e-9)
    np.testing.assert_allclose(eta_dot[:, 2], 0.1, atol=1e-15)
    # (87): psi = atan2(y_c - y, x_c - x), here unwrapped; rate pi/20, no acceleration
    bearing = np.arctan2(-d[:, 1], -d[:, 0])
    dpsi = (eta[:, 5] - bearing + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(dpsi, 0.0, atol=5e-7)  # Yaw_38 = 1.570796 is pi/2 rounded
    np.testing.assert_allclose(eta_dot[:, 5], math.pi / 20, atol=1e-15)
    assert np.all(eta_ddot[:, 5] == 0)
    # the note's closed form: x = x_c + 10 sin(pi tau / 20), y = y_c - 10 cos(pi tau / 20)
    tau = ts - T38
    np.testing.assert_allclose(eta[:, 0], VENT[0] + 10 * np.sin(np.pi * tau / 20), atol=1e-9)
    np.testing.assert_allclose(eta[:, 1], VENT[1] - 10 * np.cos(np.pi * tau / 20), atol=1e-9)
    np.testing.assert_allclose(eta[:, 5], np.pi / 2 + np.pi * tau / 20, atol=5e-7)


# --------------------------------------------------------------------------
# continuity
# --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs",
    [{}, {"radius": 5.0, "encircle_rate": 0.25, "climb_rate": -0.2, "t_final": 150.0}],
)
def test_junction_is_c1_not_c2(kwargs):
    ref = HydrothermalSurvey(**kwargs)
    eps = 1e-7
    before, at = ref(T38 - eps), ref(T38)
    # the approach's end velocity is the encircle's start velocity (r w, 0, c, 0, 0, w)
    r = kwargs.get("radius", 10.0)
    w = kwargs.get("encircle_rate", math.pi / 20)
    c = kwargs.get("climb_rate", 0.1)
    np.testing.assert_allclose(at.eta_dot, [r * w, 0, c, 0, 0, w], atol=1e-15)
    np.testing.assert_allclose(before.eta, at.eta, rtol=0, atol=1e-6)
    np.testing.assert_allclose(before.eta_dot, at.eta_dot, rtol=0, atol=1e-6)
    # the left limit of eta equals the table's P_38 exactly (the encircle starts there)
    np.testing.assert_allclose(at.eta[[0, 1, 2, 5]], TABLE[-1, 1:], rtol=0, atol=1e-12)
    # the note: "Velocity is continuous at T_38. Acceleration is not, as in the paper."
    assert np.max(np.abs(before.eta_ddot - at.eta_ddot)) > 1e-2


def test_start_is_c1_from_rest():
    before, at = REF(-1e-9), REF(0.0)
    np.testing.assert_allclose(at.eta, before.eta, atol=1e-12)
    np.testing.assert_allclose(at.eta_dot, 0.0, atol=1e-15)


def test_approach_is_c2_at_the_knots():
    for t in T_KNOTS[1:-1]:
        a, b = REF(t - 1e-7), REF(t + 1e-7)
        np.testing.assert_allclose(a.eta_ddot, b.eta_ddot, rtol=0, atol=1e-6)


# --------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"radius": 0.0}, "radius"),
        ({"radius": float("nan")}, "radius"),
        ({"encircle_rate": -0.1}, "encircle_rate"),
        ({"climb_rate": float("inf")}, "climb_rate"),
        ({"t_final": 100.0}, "t_final"),
        ({"points": [[0, 1, 2, 3]]}, "points"),
        ({"points": TABLE[:3]}, "points"),
        ({"points": TABLE[::-1]}, "points"),
        ({"points": np.where(np.arange(5) == 1, TABLE[:, 1][::-1, None], TABLE)}, "points"),
        ({"points": [[0, 0, 0, 0, 0], [1, 10, 0, 0, 0], [1.1, 10.5, 0, 0, 0], [50, 11, 0, 0, 0]]}, "points"),
        ({"points": "abc"}, "points"),
    ],
)
def test_invalid_parameters_name_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        HydrothermalSurvey(**kwargs)


def test_invalid_time():
    with pytest.raises(ValueError, match="^t"):
        REF(float("nan"))
