"""The grid of a sweep: ``--grid key=v1,v2,...`` or ``--grid key=start:stop:step`` per axis, their
product, and each combination as scenario overrides (``key=value``, as ``--set`` takes them).

A range includes its stop where the steps land on it (to 1e-9 of a step) and must hold at least one
value; a list must name at least one. Keys and values are checked when the cases are built
(:func:`pcenv.sweep.run.build_cases`), every one before any case runs.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from pcenv.errors import ConfigError

MAX_VALUES = 10_000  # per axis
MAX_CASES = 100_000  # combinations of the axes


@dataclass(frozen=True)
class Axis:
    """One grid axis: a scenario key and its values (the override texts, in order)."""

    key: str
    values: tuple[str, ...]


def _number(text: str, spec: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise ConfigError("--grid", spec, f"a range is start:stop:step of numbers; {text!r} is not a number") from None
    if not math.isfinite(x):
        raise ConfigError("--grid", spec, f"a range needs finite numbers; {text!r} is not")
    return x


def _format(x: float) -> str:
    """A range value as an override text, to 12 significant digits (250:350:50 gives 250, 300,
    350; 0.1:0.3:0.1 gives 0.1, 0.2, 0.3, not 0.30000000000000004)."""
    return f"{x:.12g}"


def parse_axis(spec: str) -> Axis:
    """``key=v1,v2,...`` or ``key=start:stop:step`` (numbers; stop included where a step lands on it)."""
    allowed = "must be key=v1,v2,... or key=start:stop:step (e.g. speed_kmh=250:350:50)"
    if not isinstance(spec, str) or "=" not in spec:
        raise ConfigError("--grid", spec, allowed)
    key, _, rest = spec.partition("=")
    key = key.strip()
    if not key:
        raise ConfigError("--grid", spec, f"names no key: {allowed}")
    rest = rest.strip()
    if not rest:
        raise ConfigError("--grid", spec, f"gives no value: {allowed}")
    parts = rest.split(":")
    if len(parts) == 3 and "," not in rest:
        start, stop, step = (_number(p.strip(), spec) for p in parts)
        if step == 0.0:
            raise ConfigError("--grid", spec, "the step of a range must not be 0")
        n = math.floor((stop - start) / step + 1e-9) + 1
        if n < 1:
            raise ConfigError("--grid", spec, f"the range is empty: from {start:g} by {step:g} never reaches {stop:g}")
        if n > MAX_VALUES:
            raise ConfigError("--grid", spec, f"the range has {n} values; at most {MAX_VALUES} per axis")
        return Axis(key, tuple(_format(start + i * step) for i in range(n)))
    if len(parts) != 1:
        raise ConfigError("--grid", spec, allowed)
    values = tuple(v.strip() for v in rest.split(","))
    if any(not v for v in values):
        raise ConfigError("--grid", spec, f"has an empty value in its list: {allowed}")
    if len(set(values)) != len(values):
        raise ConfigError("--grid", spec, "lists a value twice")
    if len(values) > MAX_VALUES:
        raise ConfigError("--grid", spec, f"has {len(values)} values; at most {MAX_VALUES} per axis")
    return Axis(key, values)


def parse_grid(specs) -> tuple[Axis, ...]:
    """The axes of ``--grid`` arguments (at least one; each key once)."""
    specs = list(specs or ())
    if not specs:
        raise ConfigError("--grid", specs, "give at least one axis, e.g. --grid speed_kmh=250:350:50")
    axes = tuple(parse_axis(s) for s in specs)
    seen = set()
    for a in axes:
        if a.key in seen:
            raise ConfigError("--grid", a.key, "is given twice: one --grid per key")
        seen.add(a.key)
    return axes


def combinations(axes: tuple[Axis, ...]) -> list[tuple[str, ...]]:
    """Every combination of the axes' values, the last axis varying fastest."""
    n = math.prod(len(a.values) for a in axes)
    if n > MAX_CASES:
        raise ConfigError("--grid", [a.key for a in axes], f"makes {n} combinations; at most {MAX_CASES}")
    return list(itertools.product(*(a.values for a in axes)))
