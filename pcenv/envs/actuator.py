"""The pantograph actuator: action -> force command -> applied force, one solver step at a time.

Chain per pantograph: command saturated at +/- ``max_force_N``, transport delay of a whole
number of solver steps, first-order lag (exact zero-order-hold discretisation), optional rate
limit, saturation again. ``step`` returns the force at the end of the solver step, which the
solver holds over that step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pcenv.config.loader import NOT_A_NUMBER, ArgumentError, lenient_float
from pcenv.errors import ConfigError

ACTUATOR_LOCATIONS = ("frame", "head")


def action_to_command_N(action: np.ndarray, max_force_N: float) -> np.ndarray:
    """The one mapping from an action in [-1, 1] (clipped) to a force command (N); 0 is passive."""
    # (np.minimum of np.maximum: np.clip's numbers, for a third of its call overhead)
    return np.minimum(np.maximum(np.asarray(action, dtype=float), -1.0), 1.0) * float(max_force_N)


def _finite(name: str, value, allowed: str, low: float | None = None, strict: bool = False) -> float:
    try:
        v = lenient_float(value, name)
    except ConfigError as exc:  # (not a number at all, or a bool or a non-finite one)
        raise ArgumentError(name, value, f"{exc.allowed}; {allowed}" if exc.allowed == NOT_A_NUMBER
                            else allowed) from None
    if low is not None and (v <= low if strict else v < low):
        raise ArgumentError(name, value, allowed)
    return v


@dataclass(frozen=True)
class ActuatorParams:
    """Actuator settings (SI units). ``location``: "frame" (the uplift DOFs) or "head" (strip centres)."""

    max_force_N: float = 150.0
    lag_s: float = 0.005
    delay_s: float = 0.005
    rate_limit_N_s: float | None = None
    location: str = "frame"

    def __post_init__(self):
        _finite("actuator.max_force_N", self.max_force_N, "must be a finite force > 0 N", 0.0, strict=True)
        _finite("actuator.lag_s", self.lag_s, "must be a finite time constant >= 0 s", 0.0)
        _finite("actuator.delay_s", self.delay_s, "must be a finite delay >= 0 s", 0.0)
        if self.rate_limit_N_s is not None:
            _finite("actuator.rate_limit_N_s", self.rate_limit_N_s, "must be None (no limit) or a rate > 0 N/s",
                    0.0, strict=True)
        if self.location not in ACTUATOR_LOCATIONS:
            raise ArgumentError("actuator.location", self.location, f"must be one of {list(ACTUATOR_LOCATIONS)}")

    @classmethod
    def from_any(cls, value) -> "ActuatorParams":
        """None (defaults), an ActuatorParams or a dict of its fields."""
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if isinstance(value, dict):
            allowed = {"max_force_N", "lag_s", "delay_s", "rate_limit_N_s", "location"}
            bad = sorted(set(value) - allowed)
            if bad:
                raise ArgumentError(f"actuator[{bad[0]!r}]", value[bad[0]], "unknown key",
                                    f"actuator[{bad[0]!r}]: unknown key; allowed keys are {sorted(allowed)}")
            return cls(**value)
        raise ArgumentError("actuator", value, "must be None, an ActuatorParams or a dict of its fields")


class Actuator:
    """Delay, lag, rate limit and saturation of ``n`` actuators, advanced once per solver step."""

    def __init__(self, params: ActuatorParams, dt_s: float, n: int = 1):
        self.params = p = params
        self.dt_s = _finite("dt_s", dt_s, "must be a finite time step > 0 s", 0.0, strict=True)
        steps = p.delay_s / self.dt_s
        self.delay_steps = int(round(steps))
        if abs(steps - self.delay_steps) > 1e-6:
            raise ArgumentError("actuator.delay_s", p.delay_s, "must be a whole number of solver steps "
                                f"(dt_s={self.dt_s:g} s), e.g. {self.delay_steps * self.dt_s:g} s")
        self.n = int(n)
        self._k = 1.0 - math.exp(-self.dt_s / p.lag_s) if p.lag_s > 0 else 1.0
        self._max_step = p.rate_limit_N_s * self.dt_s if p.rate_limit_N_s is not None else math.inf
        self.reset()

    def reset(self) -> None:
        """Zero force, zero commands in the delay line."""
        self.force_N = np.zeros(self.n)
        self._line = np.zeros((self.delay_steps, self.n))
        self._head = 0

    def step(self, command_N) -> np.ndarray:
        """Advance one solver step with ``command_N`` held over it; returns the applied force (a copy)."""
        fmax, k, dmax = self.params.max_force_N, self._k, self._max_step
        cmd = np.asarray(command_N, dtype=float).reshape(self.n)
        force = self.force_N
        line = self._line[self._head] if self.delay_steps else None
        # element by element in Python floats: the same IEEE arithmetic as array operations, without
        # their per-call overhead on these few actuators
        for i in range(self.n):
            c = min(max(float(cmd[i]), -fmax), fmax)
            if line is not None:
                c, line[i] = float(line[i]), c
            change = k * (c - float(force[i]))
            if dmax != math.inf:
                change = min(max(change, -dmax), dmax)
            force[i] = min(max(float(force[i]) + change, -fmax), fmax)
        if self.delay_steps:
            self._head = (self._head + 1) % self.delay_steps
        return force.copy()
