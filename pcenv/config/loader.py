"""Turn plain dicts (from YAML) into frozen, validated parameter dataclasses.

Every field is checked against its type hint and the bounds in its metadata
(``gt``, ``ge``, ``lt``, ``le``, ``choices``); unknown and missing keys are errors.
Cross-field rules live in each class's ``check(path)`` method. Every error is a
:class:`~pcenv.errors.ConfigError` naming the dotted key path.

Parameter objects of Python arguments (the environments' :class:`~pcenv.envs.params.EnvParams`)
use a few more field metadata keys: ``lenient`` (numbers and sequences as Python code gives
them: anything ``float()`` reads, numpy integers, numpy arrays for tuples), ``parse`` (the
argument's own reader, applied to the value first; its errors stand as they are), ``ordered``
(a tuple's items must not decrease), ``allowed`` (the field's own description of what is
allowed: any error inside the field names the field and the value as given, or the item of it
that is wrong) and ``error`` (the :class:`ConfigError` subclass to raise, e.g.
:class:`ArgumentError`). Fields without them read exactly as before.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import types
import typing
from collections.abc import Mapping
from typing import Any, Literal, Union, get_args, get_origin, get_type_hints

import numpy as np

from pcenv.errors import ConfigError

_HINTS: dict[type, dict[str, Any]] = {}
NOT_A_NUMBER = "must be a number"  # what lenient_float says of a value float() cannot read
_YAML12_FLOAT = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?")


class ArgumentError(ConfigError):
    """A :class:`ConfigError` of a Python argument, worded as keyword arguments are:
    ``name=value: allowed`` (or ``message`` where the value is not the point, e.g. an unknown key)."""

    def __init__(self, path: str, value: object, allowed: str, message: str | None = None):
        super().__init__(path, value, allowed)
        self.message = message
        self.args = (f"{path}={value!r}: {allowed}" if message is None else message,)

    def __reduce__(self):  # the arguments, not the message (the default would call __init__(message))
        return type(self), (self.path, self.value, self.allowed, self.message)


def did_you_mean(key: object, allowed) -> str:
    """``"; did you mean 'x'?"`` for the allowed name closest to a mistyped ``key``, else ``""``."""
    close = difflib.get_close_matches(str(key), [str(a) for a in allowed], n=1)
    return f"; did you mean {close[0]!r}?" if close else ""


def _hints(cls: type) -> dict[str, Any]:
    if cls not in _HINTS:
        _HINTS[cls] = get_type_hints(cls)
    return _HINTS[cls]


def _join(path: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else key


def _type_name(tp: Any) -> str:
    if tp is float:
        return "a number"
    if tp is int:
        return "an integer"
    if tp is bool:
        return "true or false"
    if tp is str:
        return "a string"
    if dataclasses.is_dataclass(tp):
        return f"a mapping of {tp.__name__} fields"
    return str(tp)


def _convert(tp: Any, value: Any, path: str, lenient: bool = False) -> Any:
    origin = get_origin(tp)
    if origin in (Union, types.UnionType):
        options = get_args(tp)
        if value is None:
            if type(None) in options:
                return None
            raise ConfigError(path, value, "a value is required here (null is not allowed)")
        non_null = [o for o in options if o is not type(None)]
        tagged = _by_kind(non_null)
        if tagged and isinstance(value, dict):
            kind = value.get("kind", next(iter(tagged)))
            if not isinstance(kind, str) or kind not in tagged:
                raise ConfigError(_join(path, "kind"), kind, f"must be one of {sorted(tagged)}")
            return _convert(tagged[kind], value, path)
        if len(non_null) == 1:
            return _convert(non_null[0], value, path, lenient)
        errors = []
        for option in non_null:
            try:
                return _convert(option, value, path, lenient)
            except ConfigError as exc:
                if exc.path != path:
                    raise  # the value had the right shape; a nested field is wrong
                errors.append(exc.allowed)
        raise ConfigError(path, value, " or ".join(errors))
    if origin is Literal:
        choices = get_args(tp)
        if value not in choices or isinstance(value, bool) != isinstance(choices[0], bool):
            raise ConfigError(path, value, f"must be one of {list(choices)}")
        return value
    if origin is tuple:
        args = get_args(tp)
        if not isinstance(value, (list, tuple, np.ndarray) if lenient else (list, tuple)):
            raise ConfigError(path, value, "must be a list")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v, _join(path, i), lenient) for i, v in enumerate(value))
        if len(value) != len(args):
            raise ConfigError(path, value, f"must be a list of exactly {len(args)} items")
        return tuple(_convert(a, v, _join(path, i), lenient) for i, (a, v) in enumerate(zip(args, value)))
    if origin in (dict, Mapping):
        key_tp, value_tp = get_args(tp) or (Any, Any)
        if not isinstance(value, dict):
            raise ConfigError(path, value, "must be a mapping")
        return {_convert(key_tp, k, path, lenient): _convert(value_tp, v, _join(path, str(k)), lenient)
                for k, v in value.items()}
    if dataclasses.is_dataclass(tp):
        return from_dict(tp, value, path)
    if tp is Any:
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(path, value, "must be true or false")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, (int, np.integer) if lenient else int):
            raise ConfigError(path, value, "must be an integer")
        return int(value) if lenient else value
    if tp is float and lenient:
        return lenient_float(value, path)
    if tp is float:
        if isinstance(value, str) and _YAML12_FLOAT.fullmatch(value.strip()):
            value = float(value)  # PyYAML (YAML 1.1) reads 1e5 and 1.8e7 as strings
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(path, value, "must be a number")
        try:
            value = float(value)
        except OverflowError:
            raise ConfigError(path, value, "must be a finite number") from None
        if not math.isfinite(value):
            raise ConfigError(path, value, "must be a finite number")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(path, value, "must be a string")
        return value
    raise TypeError(f"unsupported field type {tp!r} at {path}")  # a bug in the schema, not input


def lenient_float(value: Any, path: str = "") -> float:
    """``value`` as a finite float, read as Python code gives numbers: anything ``float()`` reads
    (ints, floats, numpy scalars, numeric strings...), bools refused. The one check of a lenient
    number (the fields with ``lenient`` metadata, the environments' reset options and other Python
    arguments); a :class:`ConfigError` at ``path`` otherwise: :data:`NOT_A_NUMBER` where ``float()``
    cannot read it, "must be a finite number" for a bool or a non-finite number."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ConfigError(path, value, NOT_A_NUMBER) from None
    if isinstance(value, (bool, np.bool_)) or not math.isfinite(number):
        raise ConfigError(path, value, "must be a finite number")
    return number


def _by_kind(options) -> dict:
    """Dataclass options told apart by a ``kind: Literal[...]`` field (first option first)."""
    out = {}
    for o in options:
        if not dataclasses.is_dataclass(o) or "kind" not in _hints(o):
            return {}
        out[get_args(_hints(o)["kind"])[0]] = o
    return out


def convert(tp: Any, value: Any, path: str = "") -> Any:
    """Validate ``value`` against any supported type hint (a dataclass, a union of them...)."""
    return _convert(tp, value, path)


def _check_bounds(meta: typing.Mapping[str, Any], value: Any, path: str, given: Any = None) -> None:
    if value is None:
        return
    values = value if isinstance(value, tuple) else (value,)
    for i, v in enumerate(values):
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            continue
        unit = f" {meta['unit']}" if "unit" in meta else ""
        # (a lenient field's error names the item as given, as one of its items' conversion does)
        at, shown = path, value
        if meta.get("lenient") and isinstance(value, tuple):
            at, shown = _join(path, i), v if given is None else given[i]
        if "gt" in meta and not v > meta["gt"]:
            raise ConfigError(at, shown, f"must be greater than {meta['gt']}{unit}")
        if "ge" in meta and not v >= meta["ge"]:
            raise ConfigError(at, shown, f"must be at least {meta['ge']}{unit}")
        if "lt" in meta and not v < meta["lt"]:
            raise ConfigError(at, shown, f"must be less than {meta['lt']}{unit}")
        if "le" in meta and not v <= meta["le"]:
            raise ConfigError(at, shown, f"must be at most {meta['le']}{unit}")
    if "min_len" in meta and isinstance(value, tuple) and len(value) < meta["min_len"]:
        raise ConfigError(path, value, f"must hold at least {meta['min_len']} items")
    if meta.get("ordered") and isinstance(value, tuple) and any(a > b for a, b in zip(value, value[1:])):
        raise ConfigError(path, value, "must be in increasing order")


def _field(tp: Any, meta: typing.Mapping[str, Any], raw: Any, path: str) -> Any:
    """One given field: read by its own ``parse`` where it has one, converted by its type hint and
    checked against its bounds; errors as its metadata words them (``allowed``, ``error``). With
    ``allowed`` the error names the field and its value as given, or the item of it that is wrong."""
    given = meta["parse"](raw) if "parse" in meta else raw
    try:
        value = _convert(tp, given, path, meta.get("lenient", False))
        _check_bounds(meta, value, path, given)
    except ConfigError as exc:
        error = meta.get("error", ConfigError)
        if "allowed" in meta:
            raise error(path, exc.value if exc.path != path else raw, meta["allowed"]) from None
        if error is ConfigError:
            raise
        raise error(exc.path, exc.value, exc.allowed) from None
    return value


def from_dict(cls: type, data: Any, path: str = "") -> Any:
    """Build dataclass ``cls`` from mapping ``data``, validating every field."""
    if isinstance(data, cls):
        return data
    if not isinstance(data, dict):
        raise ConfigError(path, data, f"must be a mapping of {cls.__name__} fields")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = [k for k in data if k not in fields]
    if unknown:
        key = unknown[0]
        raise ConfigError(
            _join(path, str(key)), data[key], f"unknown key; allowed keys are {sorted(fields)}"
        )
    hints = _hints(cls)
    kwargs = {}
    for name, f in fields.items():
        sub = _join(path, name)
        if name in data:
            kwargs[name] = _field(hints[name], f.metadata, data[name], sub)
            continue
        if f.default is not dataclasses.MISSING:
            value = f.default
        elif f.default_factory is not dataclasses.MISSING:
            value = f.default_factory()
        else:
            raise ConfigError(sub, None, f"missing required key ({_type_name(hints[name])})")
        _check_bounds(f.metadata, value, sub)
        kwargs[name] = value
    obj = cls(**kwargs)
    check = getattr(obj, "check", None)
    if callable(check):
        check(path)
    return obj


def to_dict(obj: Any) -> Any:
    """Plain-data form of a parameter object (tuples become lists, mappings are copied), for YAML
    and JSON."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {k: to_dict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    return obj


def _yaml_errors() -> tuple:
    """PyYAML raises more than YAMLError on odd input (bad dates, bad !!tags, huge ints, deep nesting)."""
    import yaml

    return (yaml.YAMLError, ValueError, TypeError, AttributeError, RecursionError, OverflowError)


class OverrideError(ConfigError):
    """A ``key=value`` string :func:`parse_override` cannot read; ``part`` says what is wrong:
    ``"form"`` (no ``=``), ``"key"`` (not a dotted path) or ``"value"`` (not YAML; ``reason`` is
    the YAML error), so that callers with their own wording can reword it."""

    def __init__(self, path: str, value: object, allowed: str, part: str, reason: BaseException | None = None):
        super().__init__(path, value, allowed)
        self.part, self.reason = part, reason


def parse_override(text: str, empty: Any = "") -> tuple[str, Any]:
    """Split ``dotted.key=value`` at the first ``=`` (the key stripped); the value is parsed as YAML
    (numbers, lists, null...), ``empty`` where it is blank. The one reader of ``key=value`` strings
    (scenario overrides, ``pcenv train --set``, ``--env-kwarg``); errors are :class:`OverrideError`."""
    import yaml

    if "=" not in text:
        raise OverrideError("--set", text, "must look like dotted.key=value", "form")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise OverrideError("--set", text, "the key must be a dotted path such as speed_kmh", "key")
    try:
        value = yaml.safe_load(raw) if raw.strip() else empty
    except _yaml_errors() as exc:
        raise OverrideError(key, raw, f"is not a valid YAML value ({exc.__class__.__name__})", "value", exc) from None
    return key, value


def apply_override(data: dict, key: str, value: Any) -> None:
    """Set ``data[a][b][c] = value`` for key ``a.b.c``; intermediate keys must exist."""
    parts = key.split(".")
    node: Any = data
    for i, part in enumerate(parts[:-1]):
        sub = ".".join(parts[: i + 1])
        if isinstance(node, list):
            node = _list_item(node, part, sub)
        elif isinstance(node, dict):
            if part not in node:
                raise ConfigError(sub, None, f"unknown key; allowed keys are {sorted(node)}")
            node = node[part]
        else:
            raise ConfigError(sub, node, "is not a mapping, so it has no sub-keys")
        if node is None:
            raise ConfigError(sub, None, "is null here, so it has no sub-keys; set it whole")
    last = parts[-1]
    if isinstance(node, list):
        _list_item(node, last, key)
        node[int(last)] = value
    elif isinstance(node, dict):
        node[last] = value  # unknown keys are reported by from_dict with the allowed list
    else:
        raise ConfigError(".".join(parts[:-1]), node, "is not a mapping, so it has no sub-keys")


def _list_item(node: list, part: str, path: str) -> Any:
    if not part.isdigit() or int(part) >= len(node):
        raise ConfigError(path, part, f"must be a list index from 0 to {len(node) - 1}")
    return node[int(part)]
