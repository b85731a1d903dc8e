"""The five studies `auvftc reproduce` runs, with the numbers and orderings the papers report.

Each study lists its comparison cases (one bundled scenario per method, identical
conditions and seeds), the rows of its table (our metric key beside the paper's
value), and the reconstructions a reader must know about. The paper values are
copied from the papers' tables (their method pages in ``docs/methods/`` say where each
comes from); a row without paper values carries the paper's qualitative claim as an
ordering of methods (best first) or a bound.

Ordering verdicts compare the paper's table *cell by cell* (not its prose where the
two disagree, e.g. study 004: its Table 3 does not support "best overall").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["Row", "Case", "Study", "STUDIES", "ordering_verdict", "run_key"]

DEG = 180.0 / math.pi

#: the tuned-gain twin of a study scenario is the bundled scenario tuned/<name> (written by `auvftc tune`)
TUNED_PREFIX = "tuned/"


@dataclass(frozen=True)
class Row:
    """One table row: our metric `key` (from `Result.metrics`) against the paper.

    `paper` maps method → the paper's value (in the row's display unit); `order`
    is the paper's ordering of methods, best (smallest) first, when the paper
    gives a claim rather than numbers; `bound` is a claimed upper bound on our
    value (e.g. "settles in about 3 s"). `scale` converts our SI value to the
    display unit (e.g. rad → deg).
    """

    key: str
    label: str
    paper: dict[str, float] = field(default_factory=dict)
    order: tuple[str, ...] = ()
    bound: float | None = None
    scale: float = 1.0
    note: str = ""


@dataclass(frozen=True)
class Case:
    label: str
    methods: dict[str, str]  # method label -> bundled scenario name
    rows: tuple[Row, ...]


@dataclass(frozen=True)
class Study:
    key: str
    title: str
    note: str  # the method page in docs/methods/
    proposed: str
    cases: tuple[Case, ...]
    reconstructions: tuple[str, ...]

    @property
    def scenarios(self) -> list[str]:
        out: list[str] = []
        for c in self.cases:
            out += [s for s in c.methods.values() if s not in out]
        return out


def run_key(scenario: str) -> str:
    """File stem under which a study's run is saved: the bundled name, or a file's stem."""
    return scenario.rsplit("/", 1)[-1][:-5] if scenario.endswith(".yaml") else scenario


def _per_dof(metric: str, label: str, unit_lin: str, values: dict[str, list[float]], angles_deg: bool = False, dofs=("x", "y", "z", "phi", "theta", "psi")):
    names = {"x": "X", "y": "Y", "z": "Z", "phi": "roll", "theta": "pitch", "psi": "yaw"}
    rows = []
    for i, d in enumerate(dofs):
        ang = d in ("phi", "theta", "psi")
        unit = ("deg" if angles_deg else "rad") if ang else unit_lin
        rows.append(
            Row(
                key=f"{metric}_{d}",
                label=f"{label} {names[d]} ({unit})",
                paper={m: v[i] for m, v in values.items()},
                scale=DEG if (ang and angles_deg) else 1.0,
            )
        )
    return tuple(rows)


def ordering_verdict(ours: dict[str, float], row: Row, *, nonfinite: str = "skip") -> str:
    """'yes' / 'no' / 'n/a': does our ordering of methods agree with the paper's for this row?

    With paper values, methods are ranked by value (ties in the paper accept either
    order); with a claimed `order`, our values must be increasing along it; with a
    `bound`, the proposed (single) value must not exceed it. Missing and non-finite
    values are left out (``nonfinite="skip"``) or count as the worst, +∞, which is
    not better than another +∞ and exceeds any bound (``nonfinite="worst"``; 'n/a'
    when every value of an ordering is +∞).
    """
    if nonfinite == "worst":
        vals = {m: (v if v is not None and math.isfinite(v) else math.inf) for m, v in ours.items()}
        if not vals or (row.bound is None and all(v == math.inf for v in vals.values())):
            return "n/a"
    elif nonfinite == "skip":
        vals = {m: v for m, v in ours.items() if v is not None and math.isfinite(v)}
    else:
        raise ValueError(f"nonfinite: must be 'skip' or 'worst', got {nonfinite!r}")
    if row.bound is not None:
        if len(vals) != 1:
            return "n/a"
        return "yes" if next(iter(vals.values())) <= row.bound else "no"
    if row.paper:
        methods = [m for m in row.paper if m in vals]
        if len(methods) < 2:
            return "n/a"
        for a in methods:
            for b in methods:
                pa, pb = row.paper[a], row.paper[b]
                if pa < pb and not vals[a] < vals[b]:
                    return "no"
        return "yes"
    if row.order:
        seq = [vals.get(m) for m in row.order]
        if any(v is None for v in seq):
            return "n/a"
        return "yes" if all(x < y for x, y in zip(seq, seq[1:])) else "no"
    return "n/a"


# --------------------------------------------------------------------------- 002
_T2 = {  # 002 Table 2: MATE per DOF (m, rad), conv time (s), consumption (1e9 N² s)
    ("no fault", "proposed"): [0.005835, 0.005216, 0.008697, 0.002535, 0.002318, 0.008297, 6.50, 4.46],
    ("no fault", "traditional"): [0.012322, 0.009210, 0.008769, 0.009238, 0.023862, 0.029805, 14.72, 10.1],
    ("faults", "proposed"): [0.007403, 0.005158, 0.008662, 0.002522, 0.002288, 0.011250, 6.50, 4.45],
    ("faults", "traditional"): [0.014043, 0.009290, 0.008509, 0.008744, 0.021107, 0.032924, 14.64, 8.82],
}


def _case002(case: str, suffix: str) -> Case:
    vals = {m: _T2[(case, m)] for m in ("proposed", "traditional")}
    rows = _per_dof("mate", "MATE", "m", {m: v[:6] for m, v in vals.items()})
    conv = {m: v[6] for m, v in vals.items()}
    rows += (
        Row("settling_all", "conv. time as defined: all |e_i| ≤ 0.01 from T on (s)", conv,
            note="never reached (∞) under the study's sensor noise: the true error keeps crossing ±0.01"),
        Row("first_entry_all_movavg", "conv. time: every e_i, 1 s centered moving average, has entered ±0.01 (s)", conv,
            note="measurable under noise; the moving average of the error also never stays within ±0.01 "
            "(settling_all_movavg = ∞), so this dates the end of the initial transient"),
        Row(
            "energy_commanded",
            "consumption ∫Σu² dt, commanded thrust (10⁹ N² s)",
            {m: v[7] for m, v in vals.items()},
            scale=1e-9,
            note="the paper's 4.46e9 exceeds the ≤ 6.5e8 N²s that eight ±900 N thrusters can apply in 100 s, so it "
            "is likely computed from the commanded, unsaturated input; ours is ≈ 17 × larger (peak commands ≈ 1.5e5 N)",
        ),
        Row(
            "energy",
            "consumption ∫Σu² dt, applied thrust (10⁹ N² s)",
            {m: v[7] for m, v in vals.items()},
            scale=1e-9,
            note="after saturation and faults; at most 6.5e8 N²s, so compare the ordering only",
        ),
    )
    return Case(case, {"proposed": f"s002_proposed_{suffix}", "traditional": f"s002_traditional_{suffix}"}, rows)


S002 = Study(
    key="002",
    title="NTSMC with adaptive reaching law, wavelet-denoised sensors, sensor + thruster faults (ROPOS → RexROV stand-in)",
    note="docs/methods/arl-ntsmc.md",
    proposed="proposed",
    cases=(_case002("no fault", "nofault"), _case002("faults", "faults")),
    reconstructions=(
        "vehicle: RexROV (ROPOS stand-in), published UUV Simulator parameters; ROPOS's own parameters are not public",
        "duration 100 s, dt 0.01 s (not given); wavelet db4 / 3 levels / soft threshold; noise unit readings (sensors.py)",
        "'traditional method' = the same NTSMC with the exponential reaching law ṡ = −k sgn(s) − q s",
        "thruster 1 'failed by 75 %' read as l11 = 0.25 (A % convention); q4 = 1e-5, σ4 = σ5 = 1e-6 (lost exponent signs; 1e6 makes all thrusters bang-bang at ±900 N even on the nominal loop)",
    ),
)

# --------------------------------------------------------------------------- 003
S003 = Study(
    key="003",
    title="Adaptive MIMO-ESO + integral SMC vs PD (60 kg six-thruster pool robot)",
    note="docs/methods/eso-ismc.md",
    proposed="MIMO-ESO ISMC",
    cases=(
        Case(
            "pool experiment (Table II)",
            {"PD": "s003_pd", "MIMO-ESO ISMC": "s003_ismc"},
            _per_dof(
                "rms",
                "sample RMS",
                "m",
                {"PD": [0.0438, 0.0539, 0.037, 5.92, 8.04, 5.48], "MIMO-ESO ISMC": [0.0209, 0.0294, 0.0143, 1.59, 2.52, 2.27]},
                angles_deg=True,
            ),
        ),
    ),
    reconstructions=(
        "M* read off C*; D* surge term completed; G* from W = B = 588.6 N, z_g = 0.05 m",
        "PD baseline structure and gains not in the seed; disturbance pulse [10, 10, 0, 0, 0, 0] N at 87 s for 0.2 s",
        "true plant 1.1 × nominal on M, C, D; experiment-like noise σ = 2 mm, 0.4°; Table II is an experiment, absolute values not expected",
        "RMS per channel as Table II defines it, sqrt(1/N Σ e(i)²) over the N control samples (metrics: mean = samples)",
        "the ISMC's yaw error grows (max |e_ψ| 0.04 rad in the first 10 s, 0.12 rad by 130 s) as the paper's adaptive gain "
        "does: ρ̂̇₁ = γ₁ λ_max(K_d) ‖s‖ has no leakage and the sensor noise keeps ‖s‖ > 0, so ρ̂₁ rises linearly "
        "(0.0016 s⁻¹, 0.20 at 130 s), the peak command from 37 N to 103 N and the time at the ±20 N limits from 9 % to 60 %. "
        "Yaw shows it because Table I's K_p,ψ = 0.06 leaves its sliding surface K_d ë + K_p ė + K_i e = 0 lightly damped "
        "(ω_n = 2.8 rad/s, ζ = 0.11; ζ = 0.5–2.7 on the other DOFs). With γ₁ = 0 max |e_ψ| stays ≤ 0.05 rad, with "
        "noise-free sensors ≤ 4e-4 rad, with K_p,ψ = 0.6 ≤ 0.014 rad: a property of the method, not a defect",
    ),
)

# --------------------------------------------------------------------------- 004
_T3 = {  # 004 Table 3: ITAE, ITASE, IASE per DOF
    "FTFTARSMC": ([206.7718, 45.3205, 33.4241, 14.3956, 24.8612, 180.7496], [2.1955, 0.1031, 1.9037, 0.0104, 0.0309, 1.6545], [0.0997, 0.0011, 1.3802, 0.0001, 0.0004, 0.0243]),
    "CWA": ([325.5508, 26.7925, 34.2774, 14.1360, 18.7225, 279.7739], [2.6156, 0.0471, 1.9877, 0.0111, 0.0196, 2.6131], [0.1369, 0.0006, 1.4256, 0.0001, 0.0002, 0.0644]),
    "CWO": ([193.1567, 41.1993, 33.3455, 20.0825, 28.9049, 207.3014], [1.9803, 0.0862, 1.8076, 0.0203, 0.0421, 2.1813], [0.0984, 0.0010, 1.3446, 0.0002, 0.0005, 0.0379]),
}
S004 = Study(
    key="004",
    title="Adaptive FTESO + fixed-time NCFTSM SMC with auxiliary anti-saturation system (70 kg torpedo, reconstructed)",
    note="docs/methods/fixed-time-fteso.md",
    proposed="FTFTARSMC",
    cases=(
        Case(
            "actuator faults (Table 3)",
            {"FTFTARSMC": "s004_ftftarsmc", "CWA": "s004_cwa", "CWO": "s004_cwo"},
            _per_dof("itae", "ITAE (rectangle sum)", "m s²", {m: v[0] for m, v in _T3.items()})
            + _per_dof("itse", "ITASE (rectangle sum)", "m² s²", {m: v[1] for m, v in _T3.items()})
            + _per_dof("ise", "IASE (rectangle sum)", "m² s", {m: v[2] for m, v in _T3.items()}),
        ),
    ),
    reconstructions=(
        "vehicle: Fossen prolate-spheroid recipe for a 1.7 m × 0.2 m, 70 kg hull, C_dc = 0.5",
        "per-DOF limits [600, 500, 500, 150, 150, 150]; plume (R7); 38-point path and encircle (§5.3); T = 200 s, dt = 1 ms",
        "the paper's claim 'best overall' is not supported by its Table 3; verdicts compare cell by cell",
        "ITAE, ITASE and IASE are left rectangle sums Σ g(t_k)·dt at dt = 1 ms over [0, 200 s] (metrics: integral_rule = rectangle)",
    ),
)

# --------------------------------------------------------------------------- 000 / 001
S000 = Study(
    key="000",
    title="RNN model-inversion SMC with a sliding-mode observer, saturation-aware reference (ODIN, horizontal plane)",
    note="docs/methods/rnn-smc-smo.md",
    proposed="faulty",
    cases=(
        Case(
            "velocity estimation (Fig. 5)",
            {"faulty": "s000_rnn_smo"},
            (
                Row("est_vel_settling", "velocity estimate enters ±0.05 and stays, before the fault (s)", bound=3.5,
                    note="paper: 'relative errors reduce to zero quickly (about 3 seconds)'; 'about 3' is accepted up to 3.5 s"),
            ),
        ),
        Case(
            "fault vs no fault",
            {"no fault": "s000_rnn_smo_nofault", "faulty": "s000_rnn_smo"},
            (
                Row("rms_x", "RMS X of η − η_R after the fault (m)", order=("no fault", "faulty"),
                    note="paper: tracking ability decreases with the fault but the path is kept; the error is the "
                    "paper's e = η_R − η against the controller's reference model (against η_d the RMS is the "
                    "reference model's lag, 0.373 m in X, identical with and without the fault)"),
                Row("rms_y", "RMS Y of η − η_R after the fault (m)", order=("no fault", "faulty")),
                Row("rms_psi", "RMS yaw of η − η_R after the fault (rad)", order=("no fault", "faulty")),
                Row("energy", "control energy ∫Σu² dt, applied thrust (N² s)", note="no claim in the paper; measured for reference"),
                Row("energy_commanded", "control energy ∫Σu² dt, commanded thrust (N² s)", note="no claim in the paper; measured for reference"),
            ),
        ),
    ),
    reconstructions=(
        "ODIN matrices are placeholders (neutrally buoyant sphere, m = 125 kg); thruster matrix sign pattern reconstructed",
        "saturation limits ±300 N (lost); reference = 2nd-order model (ω_n = 3, ζ = 0.8) from seed 001",
        "no numeric results survive in seed 000: rows carry its qualitative claims",
        "tracking error e = η − η_R against the controller's reference model, as 000 defines it (metrics: tracking_error = "
        "reference_model). The fault is applied (thruster 1's applied/commanded ratio falls to 0.5 with a 4 s time constant from "
        "20 s) and compensated (its command is 60 % larger over 95–100 s; commanded energy 7.4e5 vs 4.9e5 N² s); against η_d the RMS is the reference "
        "model's lag (X 0.373 m, Y 0.189 m, equal to 4 digits with and without the fault), which hid the fault's "
        "≤ 9 mm effect",
    ),
)

S001 = Study(
    key="001",
    title="Adaptive sliding-mode observer + RNN integral SMC vs high-gain and terminal SMO designs (ODIN figure-8)",
    note="docs/methods/asmo-rnn-ismc.md",
    proposed="ASMO",
    cases=(
        Case(
            "observer comparison (same controller gains)",
            {"ASMO": "s001_asmo", "TSMO": "s001_tsmo", "HGO": "s001_hgo"},
            (
                Row("est_vel_rms_early", "velocity estimation RMS, first 5 s (m/s, rad/s)", order=("ASMO", "TSMO", "HGO"),
                    note="paper: ASMO best in the early stage, high-gain observer worst"),
                Row("energy", "control energy ∫Σu² dt, applied thrust (N² s)", note="paper: HGO's large gain causes chattering"),
                Row("energy_commanded", "control energy ∫Σu² dt, commanded thrust (N² s)", note="paper: HGO's large gain causes chattering"),
                Row("chattering", "control total variation per second (N/s)", order=("ASMO", "TSMO", "HGO"),
                    note="paper: the high-gain observer's large gain and the terminal SMO's sign term make the control chatter"),
            ),
        ),
    ),
    reconstructions=(
        "equations of 001 were lost in extraction: observer, controller and comparison designs are reconstructions",
        "ODIN placeholder model as in 000; fault f = 0.3 incipient on thruster 1 from 20 s",
        "the ASMO's sign gain ϖ̂ (ϖ̂̇ = κ_α |Δ₁|) only grows, as the law is written (no leakage). In x and y the observer "
        "slides, but the 1 ms Euler step leaves Δ₁ chattering at ≈ 1.4e-5 m, never 0, so ϖ̂ creeps up at ≈ 3e-4 s⁻¹ "
        "(0.29 at 20 s, 0.34 at 100 s). In yaw after the fault Δ₁ stays one-signed at 7–9e-4 rad (the observer's model, "
        "the network output, lacks the fault), so ϖ̂_ψ rises at ≈ 0.015 s⁻¹ (0.23 at 20 s, 0.66 at 100 s) while |Δ₁| "
        "slowly falls: the law raising the gain to the mismatch. Not a defect; the observer's adaptation_deadzone "
        "(off, as in the paper) is the remedy for the creep",
    ),
)

STUDIES: dict[str, Study] = {s.key: s for s in (S000, S001, S002, S003, S004)}
