"""A first-order thermal model of a servo's motor, for the virtual servo's Present Temperature.

The motor heats with the square of its load (copper losses go with current squared, and current
with torque) and cools toward the ambient temperature through its case:

    dT/dt = (rise_at_stall * f**2 - (T - ambient)) / time_constant

with ``f`` the load fraction ``|applied torque| / stall torque`` (0 idle, 1 stalled at full torque,
whatever the Torque Limit), ``T`` and ``ambient`` in degC, ``time_constant`` in seconds.
``rise_at_stall`` is the brief's ``k * dT_max`` folded into one figure: the steady-state rise above
ambient of a motor held at stall torque for good.

Defaults, chosen to behave plausibly for an MX-64 / MX-28 in free air, not measured:

- ambient 30 degC (the virtual servo's power-on temperature);
- time constant 180 s: a few minutes, the order of a small geared DC motor in a plastic case;
- rise at stall 100 degC: held at stall an MX reaches the default Temperature Limit (80 degC) in
  about 2 minutes (180 s x ln 2); at half the stall torque it settles at 55 degC, so a loaded
  but not stalled arm runs warm without tripping.

Within one step the load is taken as constant and the equation is solved exactly
(:meth:`ThermalModel.step`), so large steps (a long ``VirtualBus.wait``) are stable and a
sequence of steps gives the same result as one step over the same time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "DEFAULT_AMBIENT_C",
    "DEFAULT_RISE_AT_STALL_C",
    "DEFAULT_TIME_CONSTANT_S",
    "ThermalModel",
]

DEFAULT_AMBIENT_C = 30.0
"""Ambient temperature (degC)."""

DEFAULT_TIME_CONSTANT_S = 180.0
"""Thermal time constant of motor and case (s)."""

DEFAULT_RISE_AT_STALL_C = 100.0
"""Steady-state temperature rise above ambient at sustained stall torque (degC)."""


@dataclass(frozen=True)
class ThermalModel:
    """The parameters of the first-order model (see the module docstring) and its solution.

    ``ambient_c`` in degC, ``time_constant_s`` in seconds (> 0), ``rise_at_stall_c`` in degC
    (>= 0).
    """

    ambient_c: float = DEFAULT_AMBIENT_C
    time_constant_s: float = DEFAULT_TIME_CONSTANT_S
    rise_at_stall_c: float = DEFAULT_RISE_AT_STALL_C

    def __post_init__(self) -> None:
        if not self.time_constant_s > 0:
            raise ValueError(f"time_constant_s must be positive, got {self.time_constant_s}")
        if not self.rise_at_stall_c >= 0:
            raise ValueError(f"rise_at_stall_c must be >= 0, got {self.rise_at_stall_c}")

    def steady_state(self, load_fraction: float) -> float:
        """The temperature (degC) the motor settles at under a constant load fraction (0..1+)."""
        return self.ambient_c + self.rise_at_stall_c * load_fraction**2

    def step(self, temperature_c: float, load_fraction: float, seconds: float) -> float:
        """The temperature (degC) after ``seconds`` at a constant ``load_fraction``."""
        target = self.steady_state(load_fraction)
        return target + (temperature_c - target) * math.exp(-seconds / self.time_constant_s)
