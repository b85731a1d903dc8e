"""Parts of sliding-mode controllers (docs/concepts/data-flow.md: "compositions, not monoliths").

A sliding-mode controller here is a composition of

* a **surface** (`surfaces`): s(e, ė) with the gain Λ = ∂s/∂ė and drift ṡ₀ such that
  ṡ = ṡ₀ + Λ(η̈ − η̈_d);
* a **reaching law** (`reaching`): the commanded ṡ* = law(s);
* a **switching function** (`switching`): φ(s) in place of sign(s);
* the **equivalent control** (`equivalent_acceleration`, `equivalent_control`):
  η̈* = η̈_d + (ṡ* − ṡ₀)/Λ on the nominal model through the shared
  `controllers.base.inverse_dynamics`, then allocation;
* the method's own compensation terms (observer estimate, adaptive gains, ...).
"""

from .reaching import AdaptivePowerVariableRate, BiPowerFixedTime, ConstantExponential, PowerRate, ReachingLaw
from .surfaces import (
    FixedTimeSurface,
    IntegralSurface,
    LinearSurface,
    NTSMSurface,
    PIDSurface,
    Surface,
    SurfaceTerms,
    equivalent_acceleration,
    equivalent_control,
)
from .switching import (
    SIG_EPS,
    Saturation,
    Sign,
    Switching,
    Tanh,
    WeightedTanh,
    abs_pow,
    make_switching,
    saturation,
    sig,
    sig_derivative,
    sign,
    tanh,
    weighted_tanh,
)

__all__ = [
    # switching
    "Switching", "Sign", "Saturation", "Tanh", "WeightedTanh", "make_switching",
    "sign", "saturation", "tanh", "weighted_tanh", "sig", "sig_derivative", "abs_pow", "SIG_EPS",
    # reaching
    "ReachingLaw", "ConstantExponential", "PowerRate", "BiPowerFixedTime", "AdaptivePowerVariableRate",
    # surfaces
    "Surface", "SurfaceTerms", "LinearSurface", "PIDSurface", "IntegralSurface", "NTSMSurface",
    "FixedTimeSurface", "equivalent_acceleration", "equivalent_control",
]
