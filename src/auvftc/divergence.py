"""When a run is declared diverged: the physical bounds and the reasons.

The closed loop (`auvftc.simulation.run_loop`) checks every run after each control period;
the compiled plant step (`auvftc.vehicle.kernel.rk4_steps`) checks the state bounds and
reports the first violated one as the integer value of a `Divergence` member, the loop
itself checks the controller's command. A diverged run is frozen from then on.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

__all__ = ["Divergence", "DivergenceLimits"]


@dataclass(frozen=True)
class DivergenceLimits:
    """Physical bounds beyond which a run is declared diverged."""

    max_speed: float = 20.0  # m/s, any body linear velocity component
    max_rate: float = 20.0  # rad/s, any body angular rate
    max_position: float = 1.0e5  # m
    max_pitch: float = math.radians(85.0)  # rad, |θ| (J singular at ±90°)


class Divergence(enum.IntEnum):
    """Why a run diverged; 0 (no member) means it did not.

    The state checks, in the order the plant step tests them (the first violated one is
    reported): NON_FINITE, SPEED, RATE, POSITION, PITCH. COMMAND is the loop's check of
    the controller's output before saturation (which would otherwise hide an overflow).
    The values are compiled into the plant kernel, whose numba cache is invalidated only by a
    change of vehicle/kernel.py: renumbering a member needs that cache cleared.
    """

    NON_FINITE = 1  # η or ν has a NaN or ±inf component
    SPEED = 2  # |u|, |v| or |w| > max_speed
    RATE = 3  # |p|, |q| or |r| > max_rate
    POSITION = 4  # |x|, |y| or |z| > max_position
    PITCH = 5  # |θ| > max_pitch
    COMMAND = 6  # the controller's command has a non-finite entry

    def message(self, limits: DivergenceLimits) -> str:
        """The reason in words, with the bound that was exceeded (SI units; pitch in degrees)."""
        if self is Divergence.NON_FINITE:
            return "non-finite state"
        if self is Divergence.SPEED:
            return f"a linear speed exceeded {limits.max_speed:g} m/s"
        if self is Divergence.RATE:
            return f"an angular rate exceeded {limits.max_rate:g} rad/s"
        if self is Divergence.POSITION:
            return f"the position left the ±{limits.max_position:g} m box"
        if self is Divergence.PITCH:
            return f"|pitch| exceeded {math.degrees(limits.max_pitch):.0f}° (J(η) singular at ±90°)"
        return "the controller's command is not finite (its internal states overflowed)"
