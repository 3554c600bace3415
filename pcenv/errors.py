"""Exceptions that pcenv raises on purpose: bad input and failed simulations."""

from __future__ import annotations


class PcenvError(Exception):
    """Base of every error pcenv raises deliberately (the CLI prints these in one line)."""


class ConfigError(PcenvError, ValueError):
    """A configuration value is wrong: names the key path, the value and what is allowed."""

    def __init__(self, path: str, value: object, allowed: str):
        self.path = path
        self.value = value
        self.allowed = allowed
        try:
            shown = repr(value)
        except ValueError:  # an int too long to print
            shown = f"<int of {value.bit_length()} bits>"
        if len(shown) > 120 and not isinstance(value, str):  # strings (paths) are shown whole
            shown = shown[:58] + "..." + shown[-59:]
        super().__init__(f"{path or '<root>'} = {shown}: {allowed}")


class SimulationError(PcenvError, RuntimeError):
    """A run could not go on (divergence, non-finite state, no convergence)."""

    def __init__(self, message: str, *, step: int | None = None, time_s: float | None = None):
        self.step = step
        self.time_s = time_s
        where = ""
        if step is not None:
            where = f" at step {step}"
            if time_s is not None:
                where += f" (t = {time_s:.6f} s)"
        super().__init__(f"simulation stopped{where}: {message}")


def first_line(exc: BaseException) -> str:
    """The first line of an exception's message, or its type's name when the message is empty
    (what one-line error reports quote of an error raised by other code)."""
    text = str(exc)
    return text.splitlines()[0] if text else type(exc).__name__
