"""Study files: a small format of their own that expands into scenario cases.

A study is not a scenario (the scenario schema is fixed); the bundled ones live in their own folder,
``pcenv/configs/studies/``. Format::

    study: sweep                     # what the study is for: sweep | irregularity | double | strip-stiffness
    title: "..."                     # optional, shown in the report
    bases: [seed-350-hybrid, seed-350-rigid]   # bundled scenario names or .yaml paths
    speeds_kmh: [250, 275, 300]      # optional; default: each base's own speed
    quick_speeds_kmh: [300, 350]     # optional; the speeds under --quick (default: speeds_kmh)
    set: {catenary.n_spans: 17}      # optional dotted overrides for every case (values are YAML)
    variants:                        # optional; default one unnamed variant
      nominal: {}
      soft: {set: {...}, scale: {pantograph.strip.central.material.E_Pa: 0.8}}

Every case is ``base x speed x variant``. Overrides apply in this order: the study's ``set``, the
variant's ``set``, ``speed_kmh``, the run's own overrides (``--quick`` settings, then ``--set``);
a variant's ``scale`` then multiplies the resolved numeric value at each key. Every case is
validated as a scenario when the study is expanded, so a bad value stops before anything runs.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from pcenv.config.bundled import _is_file, _read_yaml, available, bundled_file, load_raw, resolve_scenario_dict
from pcenv.config.loader import _YAML12_FLOAT, from_dict
from pcenv.config.schema import ScenarioParams
from pcenv.errors import ConfigError

STUDY_KINDS = ("sweep", "irregularity", "double", "strip-stiffness")
TOP_KEYS = ("bases", "quick_speeds_kmh", "set", "speeds_kmh", "study", "title", "variants")
VARIANT_KEYS = ("scale", "set")
_NAME = re.compile(r"[a-z0-9][a-z0-9-]*")


@dataclass(frozen=True)
class Variant:
    name: str  # "" for the single unnamed variant
    set: tuple[tuple[str, Any], ...] = ()
    scale: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class Study:
    name: str  # the file stem
    kind: str
    title: str
    bases: tuple[str, ...]
    speeds_kmh: tuple[float, ...] | None
    quick_speeds_kmh: tuple[float, ...] | None
    set: tuple[tuple[str, Any], ...]
    variants: tuple[Variant, ...]
    path: str = ""


@dataclass(frozen=True)
class Case:
    """One run of a study: a validated scenario and where it came from."""

    id: str  # file-name safe, unique over the bundled studies
    study: str
    kind: str
    base: str
    speed_kmh: float
    variant: str
    overrides: tuple[str, ...]
    scale: tuple[tuple[str, float], ...]
    scenario: ScenarioParams = field(repr=False)

    @property
    def model(self) -> str:
        """The pantograph model kind: 'hybrid', 'rigid' or 'lumped'."""
        return self.scenario.pantograph.kind


def available_studies() -> list[str]:
    return available("study")


def _study_path(ref: str):
    """The study file (a path, or the bundled resource) and its name."""
    p = Path(ref)
    if ref.endswith((".yaml", ".yml")):
        if not p.is_file():
            raise ConfigError("study", ref, "no such file")
        return p, p.stem
    bundled = bundled_file("study", ref)
    if "/" in ref or not _is_file(bundled):
        raise ConfigError("study", ref, f"unknown study; bundled ones are {available_studies()}, or give a .yaml path")
    return bundled, ref


def _speeds(value: Any, key: str) -> tuple[float, ...]:
    if not isinstance(value, list) or not value:
        raise ConfigError(key, value, "must be a non-empty list of speeds in km/h")
    out = []
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
            raise ConfigError(f"{key}[{i}]", v, "must be a positive number (km/h)")
        out.append(float(v))
    if any(b <= a for a, b in zip(out, out[1:])):
        raise ConfigError(key, value, "must be strictly increasing")
    return tuple(out)


def _dotted_mapping(value: Any, key: str, numeric: bool = False) -> tuple[tuple[str, Any], ...]:
    if value is None:
        return ()
    if not isinstance(value, dict):
        raise ConfigError(key, value, "must be a mapping of dotted scenario keys to values, e.g. {speed_kmh: 300}")
    out = []
    for k, v in value.items():
        if not isinstance(k, str) or not k or any(not part for part in k.split(".")):
            raise ConfigError(f"{key}.{k}", v, "keys must be dotted scenario paths such as catenary.n_spans")
        if numeric and (isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0):
            raise ConfigError(f"{key}.{k}", v, "must be a positive factor")
        out.append((k, float(v) if numeric else v))
    return tuple(out)


def parse_study(data: Any, name: str, path: str = "") -> Study:
    """Validate a study mapping (errors name the key, the value and what is allowed)."""
    if not isinstance(data, dict):
        raise ConfigError(name, data, "a study file must hold a YAML mapping at the top level")
    for k in data:
        if k not in TOP_KEYS:
            raise ConfigError(str(k), data[k], f"unknown key; allowed keys are {list(TOP_KEYS)}")
    kind = data.get("study")
    if kind not in STUDY_KINDS:
        raise ConfigError("study", kind, f"must be one of {list(STUDY_KINDS)}")
    title = data.get("title", "")
    if not isinstance(title, str):
        raise ConfigError("title", title, "must be a string")
    bases = data.get("bases")
    if not isinstance(bases, list) or not bases:
        raise ConfigError("bases", bases, "must be a non-empty list of bundled scenario names or .yaml paths")
    for i, b in enumerate(bases):
        if not isinstance(b, str):
            raise ConfigError(f"bases[{i}]", b, "must be a bundled scenario name or a .yaml path")
        load_raw("scenario", b, f"bases[{i}]")  # unknown names fail here, with the bundled list
    if len(set(bases)) != len(bases):
        raise ConfigError("bases", bases, "must not repeat a scenario")
    speeds = _speeds(data["speeds_kmh"], "speeds_kmh") if "speeds_kmh" in data else None
    quick = _speeds(data["quick_speeds_kmh"], "quick_speeds_kmh") if "quick_speeds_kmh" in data else None
    if quick is not None and speeds is None:
        raise ConfigError("quick_speeds_kmh", list(quick), "needs speeds_kmh as well")
    common = _dotted_mapping(data.get("set"), "set")
    raw_var = data.get("variants")
    if raw_var is None:
        variants = (Variant(""),)
    else:
        if not isinstance(raw_var, dict) or not raw_var:
            raise ConfigError("variants", raw_var, "must be a non-empty mapping of variant names to {set, scale}")
        variants = []
        for vname, body in raw_var.items():
            if not isinstance(vname, str) or not _NAME.fullmatch(vname):
                raise ConfigError(f"variants.{vname}", body,
                                  "variant names must be lower-case letters, digits and '-'")
            body = {} if body is None else body
            if not isinstance(body, dict):
                raise ConfigError(f"variants.{vname}", body, f"must be a mapping with keys {list(VARIANT_KEYS)}")
            for k in body:
                if k not in VARIANT_KEYS:
                    raise ConfigError(f"variants.{vname}.{k}", body[k],
                                      f"unknown key; allowed keys are {list(VARIANT_KEYS)}")
            variants.append(Variant(vname, _dotted_mapping(body.get("set"), f"variants.{vname}.set"),
                                    _dotted_mapping(body.get("scale"), f"variants.{vname}.scale", numeric=True)))
        variants = tuple(variants)
    return Study(name=name, kind=kind, title=title, bases=tuple(bases), speeds_kmh=speeds,
                 quick_speeds_kmh=quick, set=common, variants=variants, path=path)


def load_study(ref: str) -> Study:
    """A study from a bundled name (``pcenv/configs/studies/NAME.yaml``) or a .yaml path."""
    path, name = _study_path(ref)
    data = _read_yaml(path, "study")
    try:
        return parse_study(data, name, str(path))
    except ConfigError as exc:  # name the file as well as the key
        raise ConfigError(f"{name}: {exc.path}", exc.value, exc.allowed) from None


def _override(key: str, value: Any) -> str:
    return f"{key}={json.dumps(value)}"  # JSON is YAML, so parse_override reads it back exactly


def _get(data: Any, key: str, where: str) -> tuple[Any, Any]:
    node = data
    parts = key.split(".")
    for part in parts[:-1]:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        else:
            raise ConfigError(where, key, "no such key in the resolved scenario")
    last = parts[-1]
    if isinstance(node, list) and last.isdigit() and int(last) < len(node):
        return node, int(last)
    if isinstance(node, dict) and last in node:
        return node, last
    raise ConfigError(where, key, "no such key in the resolved scenario")


def apply_scale(data: dict, scale: Iterable[tuple[str, float]], where: str) -> None:
    for key, factor in scale:
        node, k = _get(data, key, f"{where}.{key}")
        v = node[k]
        if isinstance(v, str) and _YAML12_FLOAT.fullmatch(v.strip()):
            v = float(v)  # PyYAML (YAML 1.1) reads 70.0e9 as a string; the loader accepts it as a number
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ConfigError(f"{where}.{key}", v, "can only scale a number")
        node[k] = v * factor


def _speed_label(v: float) -> str:
    return f"{v:g}".replace(".", "p")


def case_id(study: str, base: str, speed_kmh: float, variant: str) -> str:
    base_label = Path(base).stem if base.endswith((".yaml", ".yml")) else base
    parts = [study, base_label, f"{_speed_label(speed_kmh)}kmh"] + ([variant] if variant else [])
    return "_".join(parts)


def expand(study: Study, quick: bool = False, run_overrides: Iterable[str] = ()) -> list[Case]:
    """Every case of a study, each validated as a scenario."""
    run_overrides = tuple(run_overrides)
    speeds = study.quick_speeds_kmh if quick and study.quick_speeds_kmh else study.speeds_kmh
    cases = []
    for base in study.bases:
        for v in (speeds or (None,)):
            for var in study.variants:
                overrides = [_override(k, x) for k, x in study.set] + [_override(k, x) for k, x in var.set]
                if v is not None:
                    overrides.append(_override("speed_kmh", v))
                overrides += list(run_overrides)
                label = f"{study.name} ({base}" + (f", {v:g} km/h" if v is not None else "") + \
                    (f", variant {var.name}" if var.name else "") + ")"
                try:
                    data = resolve_scenario_dict(base, overrides)
                    apply_scale(data, var.scale, f"variants.{var.name}.scale")
                    speed = float(data.get("speed_kmh", 0.0)) if v is None else v
                    cid = case_id(study.name, base, speed, var.name)
                    data["name"] = cid
                    s = from_dict(ScenarioParams, data)
                except ConfigError as exc:
                    raise ConfigError(f"{label}: {exc.path}", exc.value, exc.allowed) from None
                cases.append(Case(id=cid, study=study.name, kind=study.kind, base=base, speed_kmh=speed,
                                  variant=var.name, overrides=tuple(overrides), scale=var.scale, scenario=s))
    return cases


def expand_all(studies: Iterable[Study], quick: bool = False, run_overrides: Iterable[str] = ()) -> list[Case]:
    cases: list[Case] = []
    seen: dict[str, str] = {}
    for st in studies:
        for c in expand(st, quick, run_overrides):
            if c.id in seen:
                raise ConfigError("study", st.name, f"case {c.id} is also made by study {seen[c.id]}; rename one")
            seen[c.id] = st.name
            cases.append(c)
    return cases
