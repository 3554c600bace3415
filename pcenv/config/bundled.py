"""Find bundled YAML configs by name, resolve references, apply overrides, validate.

The bundled configurations are package data (``pcenv/configs/<kind>/NAME.yaml``), read through
:mod:`importlib.resources`, so an installed wheel finds them as a checkout does. Reproduction studies
sit in their own folder (``pcenv/configs/studies``); they are not scenarios.
"""

from __future__ import annotations

import copy
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any, Iterable

import yaml

from pcenv.config.loader import _yaml_errors, apply_override, convert, from_dict, parse_override
from pcenv.config.schema import CatenaryParams, PantographParams, ScenarioParams
from pcenv.config.strip import StripParams
from pcenv.errors import ConfigError

CONFIG_DIR: Traversable = resources.files("pcenv") / "configs"
KINDS = {"catenary": "catenaries", "pantograph": "pantographs", "scenario": "scenarios", "strip": "strips",
         "study": "studies"}


def bundled_file(kind: str, name: str) -> Traversable:
    """The bundled config ``name`` of one kind (it may not exist: check ``is_file()``)."""
    return CONFIG_DIR / KINDS[kind] / f"{name}.yaml"


def available(kind: str) -> list[str]:
    """Names of the bundled configs of one kind (catenary, pantograph, scenario, strip, study)."""
    folder = CONFIG_DIR / KINDS[kind]
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml") and p.is_file())


def _read_yaml(path: Path | Traversable, what: str) -> dict:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ConfigError(what, str(path), "is not UTF-8 text") from None
    except OSError as exc:
        raise ConfigError(what, str(path), f"cannot be read ({exc.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except _yaml_errors() as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(what, str(path), f"is not valid YAML{where}") from None
    if not isinstance(data, dict):
        raise ConfigError(what, str(path), "must hold a YAML mapping at the top level")
    return data


def _is_file(p: Path | Traversable) -> bool:
    try:
        return p.is_file()
    except (OSError, ValueError):  # a name too long for the file system, a NUL byte
        return False


def load_raw(kind: str, ref: str, path: str | None = None) -> dict:
    """The plain dict of a config given by bundled name or by file path."""
    what = path or kind
    candidate = Path(ref)
    if ref.endswith((".yaml", ".yml")) or _is_file(candidate):
        if not _is_file(candidate):
            raise ConfigError(what, ref, "no such file")
        return _read_yaml(candidate, what)
    bundled = bundled_file(kind, ref)
    if "/" in ref or not _is_file(bundled):
        if kind == "scenario" and "/" not in ref and _is_file(bundled_file("study", ref)):
            raise ConfigError(what, ref, f"is a reproduction study, not a scenario: run it with "
                                         f"`pcenv reproduce --study {ref}`; scenarios are {available(kind)}")
        raise ConfigError(what, ref, f"unknown {kind}; bundled ones are {available(kind)}, or give a .yaml path")
    return _read_yaml(bundled, what)


def _deep_merge(base: dict, extra: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _resolve_ref(kind: str, value: Any, path: str) -> Any:
    """A reference is a name/path, or a mapping with ``base`` plus overriding fields."""
    if isinstance(value, str):
        return _resolve_nested(kind, load_raw(kind, value, path), path)
    if isinstance(value, dict) and "base" in value:
        base = value["base"]
        if not isinstance(base, str):
            raise ConfigError(f"{path}.base", base, f"must name a bundled {kind} or a .yaml path")
        rest = {k: v for k, v in value.items() if k != "base"}
        return _resolve_nested(kind, _deep_merge(load_raw(kind, base, f"{path}.base"), rest), path)
    return _resolve_nested(kind, value, path)


def _resolve_nested(kind: str, data: Any, path: str) -> Any:
    """A hybrid pantograph names its strip: expand it so ``--set pantograph.strip...`` reaches it."""
    if kind == "pantograph" and isinstance(data, dict) and isinstance(data.get("strip"), str):
        data = dict(data)
        data["strip"] = load_raw("strip", data["strip"], f"{path}.strip")
    return data


def resolve_scenario_dict(ref: str | dict, overrides: Iterable[str] = ()) -> dict:
    """Scenario as one plain dict, references expanded and ``key=value`` overrides applied."""
    data = load_raw("scenario", ref) if isinstance(ref, str) else copy.deepcopy(ref)
    for kind in ("catenary", "pantograph"):
        if kind in data:
            data[kind] = _resolve_ref(kind, data[kind], kind)
    for text in overrides:
        key, value = parse_override(text)
        head = key.split(".")[0]
        if head in ("catenary", "pantograph") and key == head:
            value = _resolve_ref(head, value, head)
        apply_override(data, key, value)
    return data


def load_scenario(ref: str | dict, overrides: Iterable[str] = ()) -> ScenarioParams:
    """A validated scenario from a bundled name, a YAML path or a dict."""
    return from_dict(ScenarioParams, resolve_scenario_dict(ref, overrides))


def load_catenary(ref: str | dict, overrides: Iterable[str] = ()) -> CatenaryParams:
    data = _resolve_ref("catenary", ref, "catenary") if not isinstance(ref, dict) else copy.deepcopy(ref)
    for text in overrides:
        apply_override(data, *parse_override(text))
    return from_dict(CatenaryParams, data)


def load_pantograph(ref: str | dict, overrides: Iterable[str] = ()) -> PantographParams:
    data = _resolve_ref("pantograph", ref if not isinstance(ref, dict) else copy.deepcopy(ref), "pantograph")
    for text in overrides:
        apply_override(data, *parse_override(text))
    return convert(PantographParams, data, "")


def load_strip(ref: str | dict = "seed-strip") -> StripParams:
    """A validated strip from a bundled name (``pcenv/configs/strips/NAME.yaml``), a YAML path or a dict."""
    data = copy.deepcopy(ref) if isinstance(ref, dict) else load_raw("strip", ref)
    return from_dict(StripParams, data, "")
