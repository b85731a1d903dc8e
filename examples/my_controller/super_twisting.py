"""A super-twisting sliding-mode controller as an auvftc plug-in (example).

Sliding variable s = ė + λ e on the active DOFs (inertial frame). The commanded
acceleration is η̈_c = η̈_d − λ ė − k1 |s|^½ sign(s) + z with ż = −k2 sign(s) (the
super-twisting algorithm, Levant 1993), realised on the nominal model by the shared
inverse dynamics and allocated to the thrusters.
"""

from typing import Annotated

import numpy as np

from auvftc.actuators import Allocator
from auvftc.controllers.base import gain, inverse_dynamics, tracking_errors
from auvftc.parameters import PerRun  # "may differ between the runs of one batch"

Gain = Annotated[float | list[float], PerRun()]  # per run: stacked (B, 1) or (B, n); `gain` takes both


class SuperTwistingSMC:
    """Super-twisting SMC.

    Parameters
    ----------
    lam : float or list of float
        Surface slope λ (1/s), per active DOF.
    k1 : float or list of float
        Square-root gain (m^½/s^1.5 for positions).
    k2 : float or list of float
        Integral gain of the switching term (m/s³ for positions).
    """

    context = ("vehicle", "dt")  # the builder passes the nominal model and the control period

    def __init__(self, vehicle, dt: float, lam: Gain = 1.0, k1: Gain = 1.0, k2: Gain = 0.1):
        self.vehicle, self.dt = vehicle, float(dt)
        n = vehicle.n
        self.lam, self.k1, self.k2 = gain(lam, n, "lam"), gain(k1, n, "k1"), gain(k2, n, "k2")
        self.allocate = Allocator(vehicle.thrusters, vehicle.dofs)
        self._z, self._diag = None, {}

    def reset(self, t0, feedback, ref):
        e, _ = tracking_errors(self.vehicle, feedback, ref)
        self._z = np.zeros_like(e)

    def step(self, t, feedback, ref):
        v = self.vehicle
        e, e_dot = tracking_errors(v, feedback, ref)
        s = e_dot + self.lam * e
        acc = v.select(ref.eta_ddot) - self.lam * e_dot - self.k1 * np.sqrt(np.abs(s)) * np.sign(s) + self._z
        self._z = self._z - self.dt * self.k2 * np.sign(s)
        self._diag = {"s": s, "z": self._z}
        return self.allocate(inverse_dynamics(v, feedback.eta, feedback.eta_dot, acc))

    @property
    def diagnostics(self):
        return self._diag
