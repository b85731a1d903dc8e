"""Report figures: titled axes with units, equal-aspect paths, one colour per method, readable thruster load."""

import numpy as np

from auvftc.report import figures as fg
from auvftc.report import reproduce as rp
from auvftc.report.studies import STUDIES


def test_thruster_load_of_bang_bang_and_idle_commands():
    t = np.arange(1000) * 0.01
    u = np.zeros((1000, 2))
    u[:500, 0] = np.where(np.arange(500) % 2, 900.0, -900.0)  # bang-bang at the limits, first half
    u[:500, 1] = 100.0
    c, peak, share = fg.thruster_load(t, u, np.array([-900.0, -900.0]), np.array([900.0, 900.0]), n_windows=10)
    assert c.size == 10 and np.allclose(c, [0.5 * (t[i * 100] + t[i * 100 + 99]) for i in range(10)])
    assert np.allclose(peak[:5], 900.0) and np.allclose(peak[5:], 0.0)
    assert np.allclose(share[:5], 50.0) and np.allclose(share[5:], 0.0)  # one of two thrusters at a limit
    _, _, none = fg.thruster_load(t, u, n_windows=4)
    assert np.isnan(none).all()


def test_one_colour_per_method_across_studies():
    colors = fg.method_colors(list(STUDIES.values()))
    assert len(set(colors.values())) == len(colors) or len(colors) > len(fg.PALETTE)
    assert set(colors) >= {m for st in STUDIES.values() for c in st.cases for m in c.methods}
    # a method keeps its colour whichever studies a report (or a static figure) shows
    assert fg.method_colors([STUDIES["003"]]) == fg.method_colors() == colors


def test_every_interactive_figure_has_axis_titles_and_the_path_equal_aspect(tmp_path, fake_study):
    import re

    out = tmp_path / "out"
    rp.run_studies(["zz"], out, robustness=False)
    colors = fg.method_colors([fake_study])
    figs = fg.figure_objects(fake_study, out, colors)
    assert [t for t, _, _ in figs] == ["horizontal path", "tracking errors", "thruster load"]  # PD logs no states
    for title, _, fig in figs:
        layout = fig.to_plotly_json()["layout"]
        axes = {k: v for k, v in layout.items() if re.fullmatch(r"[xy]axis\d*", k)}
        assert axes, title
        for k, ax in axes.items():
            text = (ax.get("title") or {}).get("text") or ""
            assert text or ax.get("matches"), (title, k)
            if text:
                assert re.search(r"\(.+\)", text), (title, k, text)  # a unit in parentheses
        if title == "horizontal path":
            assert layout["yaxis"]["scaleanchor"] == "x" and layout["yaxis"]["scaleratio"] == 1
        # one colour per method, in every figure
        for tr in fig.data:
            if tr.name in colors:
                assert tr.line.color == colors[tr.name], (title, tr.name)
    divs = fg.interactive_figures(fake_study, out, colors)
    assert [t for t, _ in divs] == [t for t, _, _ in figs] and all("fig-zz-" in d for _, d in divs)


def test_state_labels_name_every_logged_controller_state():
    import inspect

    import auvftc.controllers as ctl

    src = "".join(inspect.getsource(m) for m in (ctl.fixed_time, ctl.ismc, ctl.ntsmc, ctl.rnn_smc))
    import re

    logged = set()
    for block in re.findall(r"self\._diag = \{(.*?)\}", src, re.S):
        logged |= set(re.findall(r"\"(\w+)\":", block))
    logged -= set(fg._SKIP_STATES)
    logged -= {"norm_"}  # the network norms come from norms()
    missing = sorted(n for n in logged if n not in fg.STATE_LABELS)
    assert not missing, missing
    for name, (human, unit) in fg.STATE_LABELS.items():
        assert human and unit, name
    assert {f"norm_{k}" for k in ("W", "alpha", "beta", "gamma")} <= set(fg.STATE_LABELS)
