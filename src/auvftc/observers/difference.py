"""Velocity by backward difference of the measured pose — the "no observer" baseline.

    η̇̂_k = (y_k − y_{k−1}) / h,   η̇̂_0 = 0

Seed 003's conventional PD differentiates the measured positions this way (note 003
§4.1, R15; the paper stresses that this is what its ESO avoids). Angle differences
are wrapped so a ±π crossing of a measured yaw does not produce a spike.
"""

from __future__ import annotations

import numpy as np

from ..rotations import wrap_angle
from ..vehicle.model import VehicleModel
from .base import Estimate

__all__ = ["BackwardDifference"]


class BackwardDifference:
    """η̇̂ from the backward difference of the measured pose (note 003 §4.1, R15)."""

    context = ("vehicle", "dt")  # build context (auvftc.contracts)

    disturbance_kind = None

    def __init__(self, vehicle: VehicleModel, dt: float):
        self.vehicle = vehicle
        self.dt = float(dt)
        self._y = None
        self._t = None
        self._rate = None

    def reset(self, t0: float, y0: np.ndarray) -> None:
        self._y = np.array(y0, dtype=float)
        self._t = float(t0)
        self._rate = np.zeros_like(self._y)

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> Estimate:
        y = np.asarray(y, dtype=float)
        h = float(t) - self._t
        if h > 0:
            dy = y - self._y
            dy[..., 3:] = wrap_angle(dy[..., 3:])
            self._rate = self.vehicle.mask(dy / h)
            self._y = y.copy()
            self._t = float(t)
        zero = np.zeros(y.shape[:-1] + (self.vehicle.n,))
        return Estimate(y.copy(), self._rate.copy(), None, zero)

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        return {}
