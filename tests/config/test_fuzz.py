"""Property tests: whatever the input, the config loader answers with a ScenarioParams or a ConfigError.

Every test starts from the resolved dict of the bundled ``en50318`` scenario and mutates it
(replaced leaves, removed keys, added unknown keys), or feeds the YAML file loader and the
``--set`` parser random text. No catenary model is built here: ``from_dict`` alone is fast.

Known source bugs (see the strict xfail tests at the end of test_loader.py) are kept out of the
strategies, so these tests stay green and still catch anything new:
  * integers are kept below 10**300 (float() of a larger int overflows in the loader),
  * generated YAML text has no ``!`` (tags such as ``!!float abc``) and no ``dddd-dd-dd``
    (dates such as 2024-13-01): PyYAML raises ValueError / AttributeError on those, which
    the loader does not catch,
  * strings are at most 40 characters (a reference name over 255 bytes raises OSError).
"""

from __future__ import annotations

import copy
import dataclasses
import math
import re

import pytest
import yaml
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from pcenv.config import ScenarioParams, from_dict, load_scenario
from pcenv.errors import ConfigError

from ._util import (
    base_scenario,
    dict_paths,
    field_at,
    format_path,
    get_at,
    head,
    is_required,
    leaf_paths,
    schema_class_at,
    top_level_keys,
)

# Examples per property test; the file has FUZZ_TESTS of them, so at least 2,000 examples in all.
EXAMPLES = 500
FUZZ_TESTS = 5
assert EXAMPLES * FUZZ_TESTS >= 2000

FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,  # write nothing outside the test tree
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large],
)

MAX_INT = 10**300  # larger ints hit the known float() overflow bug
BASE = base_scenario()
TOP = top_level_keys()
LEAVES = leaf_paths(BASE)

_TIMESTAMP = re.compile(r"[0-9]{4}-[0-9]{1,2}-[0-9]{1,2}")  # PyYAML's implicit date/timestamp prefix

# --------------------------------------------------------------------------- strategies

texts = st.text(max_size=40)
special_floats = st.sampled_from([0.0, -0.0, 1.0e308, -1.0e308, 5e-324, -5e-324, 1.0e-300, math.nan,
                                  math.inf, -math.inf, 0.95, 1.0e6, -1.0])
ints = st.integers(min_value=-MAX_INT, max_value=MAX_INT)
small_ints = st.integers(min_value=-3, max_value=20)
scalars = st.one_of(
    texts,
    st.none(),
    st.booleans(),
    ints,
    small_ints,
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1.0e4, max_value=1.0e4),
    special_floats,
)
keys = st.one_of(st.text(min_size=1, max_size=12), st.integers(-5, 5), st.booleans(), st.none())
values = st.recursive(
    scalars,
    lambda children: st.one_of(
        st.lists(children, max_size=5),
        st.dictionaries(keys, children, max_size=4),
    ),
    max_leaves=12,
)


def _near(original):
    """Values close to a valid leaf, so that cross-field rules get exercised too."""
    if isinstance(original, bool):
        return st.booleans()
    if isinstance(original, int):
        return st.integers(min_value=original - 10, max_value=original + 10)
    if isinstance(original, float):
        return st.one_of(
            st.floats(min_value=-2.0, max_value=2.0).map(lambda f: original * f),
            st.floats(min_value=-2.0, max_value=2.0).map(lambda f: original + f * max(abs(original), 1.0)),
            st.just(-original),
            st.just(0.0),
        )
    return values


def _apply(data: dict, op: str, draw) -> tuple[str, object] | None:
    """Apply one random mutation in place; return (kind, the key it touched) for add/remove."""
    if op == "replace":
        leaves = leaf_paths(data)
        if not leaves or leaves == [()]:
            return None
        path = draw(st.sampled_from(leaves))
        if not path:
            return None
        original = get_at(data, path)
        get_at(data, path[:-1])[path[-1]] = draw(st.one_of(values, _near(original)))
        return None
    if op == "delete":
        parents = [p for p in dict_paths(data) + _list_paths(data) if get_at(data, p)]
        if not parents:
            return None
        parent = draw(st.sampled_from(parents))
        node = get_at(data, parent)
        key = draw(st.sampled_from(list(node.keys()) if isinstance(node, dict) else list(range(len(node)))))
        del node[key]
        return ("removed", format_path(parent + (key,), data) if isinstance(node, dict) else None)
    if op == "add":
        parent = draw(st.sampled_from(dict_paths(data)))
        node = get_at(data, parent)
        key = draw(keys)
        node[key] = draw(values)
        return ("added", format_path(parent + (key,), data))
    raise AssertionError(op)


def _list_paths(data, prefix=()):
    out = []
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, list) else ()
    for k, v in items:
        if isinstance(v, list):
            out.append(prefix + (k,))
        out.extend(_list_paths(v, prefix + (k,)))
    return out


def _check_outcome(data, touched: set[str]):
    """``from_dict`` returns a ScenarioParams or raises a ConfigError at a sensible path."""
    try:
        result = from_dict(ScenarioParams, data)
    except ConfigError as exc:
        assert isinstance(exc.path, str) and exc.path, f"empty path: {exc}"
        assert exc.path in touched or head(exc.path) in TOP, f"unexpected path {exc.path!r}: {exc}"
        assert isinstance(exc.allowed, str) and exc.allowed
        assert str(exc).startswith(f"{exc.path} = ")
        event(f"ConfigError: {_reason(exc)}")
        return exc
    assert isinstance(result, ScenarioParams)
    event("valid ScenarioParams")
    return result


def _reason(exc: ConfigError) -> str:
    """A short label of what the error is about, for hypothesis' statistics (--hypothesis-show-statistics)."""
    return re.sub(r"[\[(].*", "", exc.allowed)[:40].strip()


# --------------------------------------------------------------------------- from_dict properties


@FUZZ
@given(data=st.data())
def test_mutated_scenario_gives_params_or_config_error(data):
    mutated = copy.deepcopy(BASE)
    touched: set[str] = set()
    ops = data.draw(st.lists(st.sampled_from(["replace", "replace", "delete", "add"]), min_size=1, max_size=4))
    for op in ops:
        record = _apply(mutated, op, data.draw)
        if record and record[1] is not None:
            touched.add(record[1])
    outcome = _check_outcome(mutated, touched)
    if isinstance(outcome, ScenarioParams):
        # whatever was accepted is frozen, finite and in range
        assert outcome.speed_kmh > 0 and math.isfinite(outcome.speed_kmh)
        assert outcome.end_m <= outcome.catenary.length_m


def _wrong_type_values(original):
    """Values that no field of ``original``'s type accepts (never None: some numbers may be null)."""
    digit_free = st.text(alphabet=st.characters(blacklist_categories=("Nd", "Cs")), max_size=20)
    lists = st.lists(scalars, max_size=3)
    maps = st.dictionaries(st.text(max_size=5), scalars, max_size=3)
    if isinstance(original, bool):
        return st.one_of(digit_free, ints, st.floats(), lists, maps)
    if isinstance(original, int):  # an integer field takes no float, not even 10.0
        return st.one_of(digit_free, st.booleans(), st.floats(), lists, maps)
    if isinstance(original, float) or original is None:  # None: a number that may be null (solver.dt_s)
        return st.one_of(digit_free, st.booleans(), lists, maps)
    if isinstance(original, str):
        return st.one_of(ints, st.floats(), st.booleans(), lists, maps)
    raise AssertionError(type(original))


@FUZZ
@given(data=st.data())
def test_wrongly_typed_leaf_is_reported_at_its_exact_path(data):
    path = data.draw(st.sampled_from(LEAVES))
    original = get_at(BASE, path)
    value = data.draw(_wrong_type_values(original))
    mutated = copy.deepcopy(BASE)
    get_at(mutated, path[:-1])[path[-1]] = value
    with pytest.raises(ConfigError) as info:
        from_dict(ScenarioParams, mutated)
    assert info.value.path == format_path(path, BASE), str(info.value)
    assert info.value.value == value or info.value.value is value or value != value


@FUZZ
@given(data=st.data())
def test_unknown_key_is_reported_at_its_exact_path(data):
    parent = data.draw(st.sampled_from(dict_paths(BASE)))
    cls = schema_class_at(parent)
    names = {f.name for f in dataclasses.fields(cls)}
    key = data.draw(st.one_of(st.text(min_size=1, max_size=20), st.integers(), st.booleans(), st.none())
                    .filter(lambda k: k not in names))
    mutated = copy.deepcopy(BASE)
    get_at(mutated, parent)[key] = data.draw(values)
    with pytest.raises(ConfigError) as info:
        from_dict(ScenarioParams, mutated)
    err = info.value
    expected = format_path(parent + (key,), mutated)
    assert err.path == expected, str(err)
    assert "unknown key" in err.allowed
    for name in names:  # the message lists every allowed key
        assert repr(name) in err.allowed


KEY_PATHS = [parent + (key,) for parent in dict_paths(BASE) for key in get_at(BASE, parent)]


@pytest.mark.parametrize("path", KEY_PATHS, ids=lambda p: format_path(p))
def test_removing_any_key(path):
    # Exhaustive rather than random: a required key gives an error at exactly its path,
    # an optional one falls back to its default.
    mutated = copy.deepcopy(BASE)
    del get_at(mutated, path[:-1])[path[-1]]
    f, _ = field_at(path)
    dotted = format_path(path, BASE)
    if is_required(f):
        with pytest.raises(ConfigError) as info:
            from_dict(ScenarioParams, mutated)
        assert info.value.path == dotted and "missing required key" in info.value.allowed
    else:
        try:
            from_dict(ScenarioParams, mutated)
        except ConfigError as exc:  # a default may break a cross-field rule, never be "missing"
            assert not (exc.path == dotted and "missing" in exc.allowed), str(exc)


# --------------------------------------------------------------------------- YAML text and --set strings

YAML_ALPHABET = st.sampled_from(list("abcdefgnstuxyz_019.-+eE:,[]{}'\"#|>&*?%@` \t\n") +
                                ["\u00e9", "\u2028", "\x00", "\x85", "\ufeff", "true", "null", ".nan", ".inf",
                                 "catenary", "speed_kmh", "name", "0x1F", "0o17", "1e400", "~", "<<"])


def _yaml_like(draw) -> str:
    kind = draw(st.sampled_from(["tokens", "text", "bundled-edit", "dump"]))
    if kind == "tokens":
        text = "".join(draw(st.lists(YAML_ALPHABET, max_size=60)))
    elif kind == "text":
        text = draw(st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=120))
    elif kind == "bundled-edit":
        lines = yaml.safe_dump(BASE, sort_keys=False).splitlines()
        for _ in range(draw(st.integers(1, 4))):
            i = draw(st.integers(0, len(lines) - 1))
            action = draw(st.sampled_from(["drop", "cut", "insert", "indent"]))
            if action == "drop":
                lines.pop(i)
            elif action == "cut":
                lines[i] = lines[i][: draw(st.integers(0, max(len(lines[i]) - 1, 0)))]
            elif action == "insert":
                lines.insert(i, "".join(draw(st.lists(YAML_ALPHABET, max_size=15))))
            else:
                lines[i] = " " * draw(st.integers(1, 3)) + lines[i]
            if not lines:
                break
        text = "\n".join(lines)
    else:
        mutated = copy.deepcopy(BASE)
        for op in draw(st.lists(st.sampled_from(["replace", "delete", "add"]), min_size=1, max_size=3)):
            _apply(mutated, op, draw)
        text = yaml.safe_dump(mutated, allow_unicode=draw(st.booleans()))
    assume("!" not in text and not _TIMESTAMP.search(text))  # known PyYAML-exception bugs
    return text


@pytest.fixture(scope="module")
def yaml_file(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz") / "scenario.yaml"


@FUZZ
@given(data=st.data())
def test_random_yaml_file_gives_params_or_config_error(yaml_file, data):
    text = _yaml_like(data.draw)
    yaml_file.write_text(text, encoding="utf-8")
    try:
        result = load_scenario(str(yaml_file))
    except ConfigError as exc:
        # the file itself, a scenario key, or a top-level key the file added
        try:
            parsed = yaml.safe_load(text)
        except yaml.YAMLError:
            parsed = None
        added = {str(k) for k in parsed} if isinstance(parsed, dict) else set()
        assert isinstance(exc.path, str)
        assert exc.path == "scenario" or exc.path in added or head(exc.path) in TOP | added, str(exc)
        event(f"ConfigError: {_reason(exc)}")
    else:
        assert isinstance(result, ScenarioParams)
        event("valid ScenarioParams")


OVERRIDE_KEYS = sorted({".".join(str(p) for p in path) for path in LEAVES} |
                       {".".join(str(p) for p in path[:-1]) for path in LEAVES if len(path) > 1})


@FUZZ
@given(data=st.data())
def test_random_override_gives_params_or_config_error(data):
    key = data.draw(st.one_of(
        st.sampled_from(OVERRIDE_KEYS),
        st.sampled_from(OVERRIDE_KEYS).map(lambda k: k + "." + "x"),
        st.text(alphabet="abc._0123=", max_size=12),
    ))
    raw = data.draw(st.one_of(
        st.lists(YAML_ALPHABET, max_size=12).map("".join),
        texts,
        st.floats(min_value=-1.0e4, max_value=1.0e4).map(repr),
        small_ints.map(str),
        values.map(lambda v: yaml.safe_dump(v, default_flow_style=True).strip()),
    ))
    text = data.draw(st.sampled_from([f"{key}={raw}", f"{key}{raw}", raw]))
    assume("!" not in text and not _TIMESTAMP.search(text))  # known PyYAML-exception bugs
    try:
        result = load_scenario("en50318", [text])
    except ConfigError as exc:
        assert isinstance(exc.path, str) and exc.path, str(exc)
        event(f"ConfigError: {_reason(exc)}")
    else:
        assert isinstance(result, ScenarioParams)
        event("valid ScenarioParams")
