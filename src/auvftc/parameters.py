"""Component parameters: which may differ between the runs of a batch, and the one number validator.

**Per-run parameters.** A component's scenario parameters are the typed parameters of
its constructor (`auvftc.scenario.registry` derives the schema from them). A parameter
that may differ between the runs of one batch says so in its annotation::

    k1: Annotated[float, PerRun()]                  # or the alias PerRunGain
    onset: Annotated[float, PerRun(rank=0)]         # or the alias PerRunScalar
    kp: Annotated[list[float], PerRun()]            # or the alias PerRunVector

When B runs of a batch give the parameter different values, the builder calls the
constructor **once** with the values stacked along a leading batch axis:

* a number becomes an array of shape ``(B,) + (1,) * rank``: ``rank = 1`` (the default,
  `PerRunGain`) where the value multiplies per-run vectors such as a DOF vector (B, n) or
  thruster commands (B, m); ``rank = 0`` (`PerRunScalar`) where it stands for one number
  per run, e.g. a time compared with the clock or a speed;
* a list of numbers of shape ``s`` becomes an array of shape ``(B,) + s``.

When every run gives the same value, the constructor gets that value as written (so a
batch of identical runs is the single run B times). A parameter without the
declaration (strings, flags, indices, and numbers that fix the structure of a run, such
as a sensor's sample rate) must be equal in every run, or the runs cannot share a batch
and the builder says which key differs. The constructor of a component with per-run
parameters must therefore accept both forms; `number` validates either.

`per_run_declarations` reads the declarations of a constructor; `auvftc list components
--params` shows them, and campaign specs consult them to decide whether a campaign's
randomised keys can be simulated as one batch.
"""

from __future__ import annotations

import math
import typing
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np

__all__ = ["PerRunArray", "is_per_run", "PerRun", "PerRunGain", "PerRunScalar", "PerRunVector", "PerRunNumbers", "per_run_declarations",
           "stack_values", "number", "per_dof", "column"]


class PerRunArray(np.ndarray):
    """Per-run values of one parameter stacked along the leading batch axis (`stack_values`).

    A plain ndarray apart from its type, which tells a constructor that axis 0 is the
    batch axis where the single-run forms of a parameter would be ambiguous (e.g. B
    per-run rows of 6 numbers against one run's k rows of 6). Validation (`number`)
    returns plain arrays.
    """


def is_per_run(value) -> bool:
    """True if `value` holds per-run values with the batch axis leading (`PerRunArray`)."""
    return isinstance(value, PerRunArray)


@dataclass(frozen=True)
class PerRun:
    """Declaration (annotation metadata) that a parameter may differ between the runs of a batch.

    rank : int
        For a number: the count of trailing unit axes after the batch axis, i.e. the stacked
        shape is ``(B,) + (1,) * rank``. Lists of numbers keep their own shape after the batch
        axis.
    """

    rank: int = 1


PerRunGain = Annotated[float, PerRun(1)]
PerRunScalar = Annotated[float, PerRun(0)]
PerRunVector = Annotated[list[float], PerRun()]
PerRunNumbers = Annotated[typing.Union[float, list[float]], PerRun(1)]


def per_run_declarations(fn) -> dict[str, PerRun]:
    """The parameters of a constructor (or factory) that declare `PerRun`: name -> declaration."""
    try:
        hints = typing.get_type_hints(fn, include_extras=True)
    except Exception:  # noqa: BLE001 - unresolvable hints: nothing is declared
        return {}
    out: dict[str, PerRun] = {}
    for name, ann in hints.items():
        if typing.get_origin(ann) is Annotated:
            for meta in ann.__metadata__:
                if isinstance(meta, PerRun):
                    out[name] = meta
    return out


def _is_real(x) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def stack_values(values: list, decl: PerRun, where: str) -> np.ndarray:
    """The per-run values of one parameter stacked along a leading batch axis (module docstring).

    Raises ValueError naming `where` if the runs give values of different forms (a number in
    one run, a list in another; lists of different shapes) or values that are not numbers.
    """
    def form(v):
        if _is_real(v):
            return ()
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            return None
        return a.shape if a.ndim else None

    forms = [form(v) for v in values]
    if any(f is None for f in forms):
        raise ValueError(f"{where}: only numbers, or lists of numbers, can differ between the runs of a batch")
    if len(set(forms)) > 1:
        raise ValueError(f"{where}: has a different form in different runs ({', '.join(sorted({str(list(f)) if f else 'a number' for f in forms}))})")
    out = np.array([np.asarray(v, dtype=float) for v in values], dtype=float)
    if forms[0] == ():
        out = out.reshape((len(values),) + (1,) * decl.rank)
    return out.view(PerRunArray)


def number(name: str, value: Any, *, gt: float | None = None, ge: float | None = None,
           lt: float | None = None, le: float | None = None) -> Any:
    """A validated real number, or array of them: finite and within the given bounds.

    The one validator of numeric component parameters. A scalar (int, float, NumPy scalar,
    0-d array) is returned as a float; a list or array (e.g. a per-DOF vector, or a per-run
    parameter stacked along the batch axis) as a float array, every entry checked. Raises
    ValueError ``"<name>: must be ..., got <value>"`` (the parameter name first, so the
    builder can point at the key).
    """
    if isinstance(value, (float, int)) and not isinstance(value, bool):  # the common case, also on per-step paths
        x = float(value)
        if (math.isfinite(x) and (gt is None or x > gt) and (ge is None or x >= ge)
                and (lt is None or x < lt) and (le is None or x <= le)):
            return x
    if isinstance(value, (bool, np.bool_, str, bytes)) or value is None:
        raise ValueError(f"{name}: must be a number, got {value!r}")
    if _is_real(value) or (isinstance(value, np.ndarray) and value.ndim == 0):
        try:
            x: Any = float(value)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"{name}: must be a number, got {value!r}") from None
        arr = None
    else:
        try:
            arr = np.array(value, dtype=float)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"{name}: must be a number or a list of numbers, got {value!r}") from None
        x = arr
    vals = np.atleast_1d(x) if arr is None else arr
    shown = lambda: (value if arr is None else (vals.tolist() if vals.size <= 12 else f"an array of shape {vals.shape}"))  # noqa: E731
    if not np.all(np.isfinite(vals)):
        raise ValueError(f"{name}: must be finite, got {shown()!r}")
    for bound, ok, sym in ((gt, np.greater, ">"), (ge, np.greater_equal, "≥"), (lt, np.less, "<"), (le, np.less_equal, "≤")):
        if bound is not None and not np.all(ok(vals, bound)):
            raise ValueError(f"{name}: must be {sym} {bound:g}, got {shown()!r}")
    return x


def per_dof(name: str, value: Any, n: int, *, gt: float | None = None, ge: float | None = None) -> np.ndarray:
    """A per-DOF parameter as an array (n,), or (B, n) for per-run values; validated by `number`.

    Accepted: a number (every DOF), a list of 1 or n numbers, and per-run values stacked along
    the batch axis (`PerRun`, rank 1): (B, 1) or (B, n).
    """
    g = np.asarray(number(name, value, gt=gt, ge=ge), dtype=float)
    if g.ndim == 0 or g.shape == (1,):
        return np.full(n, float(g.reshape(())))
    if g.ndim >= 2 and g.shape[-1] == 1:
        return np.ascontiguousarray(np.broadcast_to(g, g.shape[:-1] + (n,)))
    if g.shape[-1] != n:
        raise ValueError(f"{name}: expected a scalar or {n} values (one per active DOF), got shape {g.shape}")
    return g


def column(value: Any) -> Any:
    """A per-run scalar (B,) as a column (B, 1), to broadcast against per-DOF vectors (B, n);
    a plain number (or 0-d array) is returned unchanged."""
    return value[..., None] if np.ndim(value) else value
