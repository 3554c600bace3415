"""FastCall (pcenv/solver/fastcall.py): the compiled overload called without the dispatcher's type
resolution gives what the dispatcher gives, follows the arguments' types, and skips the resolution
when nothing changed."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pytest
from numba import config, njit

from pcenv.solver.fastcall import FastCall


class Pair(NamedTuple):
    a: np.ndarray
    b: np.ndarray


needs_jit = pytest.mark.skipif(config.DISABLE_JIT, reason="compiled overloads only exist with the JIT on")


@njit(cache=False)
def _weighted(pair, w, k):
    acc = 0.0
    for i in range(pair.a.size):
        acc += pair.a[i] * pair.b[i] * w
    return acc + k


@needs_jit
def test_same_results_as_the_dispatcher_and_types_followed():
    fast = FastCall(_weighted)
    p = Pair(np.arange(5.0), np.linspace(0.0, 1.0, 5))
    assert fast(p, 0.5, 3) == _weighted(p, 0.5, 3)
    assert fast(p, 2.0, 1) == _weighted(p, 2.0, 1)  # same types: the remembered entry point
    q = Pair(np.arange(5), np.arange(5))  # integer arrays: another overload, resolved anew
    assert fast(q, 1.0, 0) == _weighted(q, 1.0, 0) == 30.0
    assert fast(p, 1.0, 0.5) == _weighted(p, 1.0, 0.5)  # a float for the int: resolved anew too
    assert len(_weighted.overloads) == 3
    view = Pair(np.arange(10.0)[::2], np.ones(5))  # a strided view is another array type
    assert fast(view, 1.0, 0) == _weighted(view, 1.0, 0) == 20.0


@needs_jit
def test_the_type_resolution_is_skipped_once_known(monkeypatch):
    fast = FastCall(_weighted)
    p = Pair(np.ones(3), np.ones(3))
    fast(p, 1.0, 0)
    calls = []
    real = _weighted.typeof_pyval
    monkeypatch.setattr(_weighted, "typeof_pyval", lambda v: calls.append(v) or real(v))
    for _ in range(5):
        assert fast(p, 1.0, 0) == 3.0
    assert calls == []
    fast(Pair(np.ones(3), np.ones(3)), 1.0, 0)  # another tuple: its types are resolved (once)
    assert len(calls) == 3
    fast(p, 1.0, 0)
    assert len(calls) == 3


def test_a_plain_function_is_called_as_it_is():
    def plain(x, y):
        return x + y

    assert FastCall(plain)(2, 3) == 5


@needs_jit
def test_only_the_last_few_argument_sets_are_held():
    fast = FastCall(_weighted)
    for _ in range(FastCall.KEEP + 5):
        fast(Pair(np.ones(2), np.ones(2)), 1.0, 0)
    assert len(fast._known) == FastCall.KEEP


@njit(cache=False)
def _rows_sum(rows, pair, w):
    acc = 0.0
    for r in rows:
        acc += pair.a[r] * pair.b[r] * w
    return acc


@needs_jit
def test_bound_resolves_the_arguments_after_the_first_once(monkeypatch):
    """bound(args): None until a call with those arguments resolved them; then an entry point that
    gives the dispatcher's results for any rows (int64 vectors), with no type resolution per call."""
    fast = FastCall(_rows_sum)
    p = Pair(np.arange(6.0), np.linspace(0.0, 1.0, 6))
    assert fast.bound((p, 2.0)) is None
    rows = np.arange(6, dtype=np.int64)
    assert fast(rows[:0], p, 2.0) == 0.0
    entry = fast.bound((p, 2.0))
    assert entry is not None
    calls = []
    real = _rows_sum.typeof_pyval
    monkeypatch.setattr(_rows_sum, "typeof_pyval", lambda v: calls.append(v) or real(v))
    for chunk in (rows[:2], rows[2:5], rows[5:]):
        assert entry(chunk, p, 2.0) == _rows_sum.py_func(chunk, p, 2.0)
    assert calls == []
    assert fast.bound((Pair(np.ones(6), np.ones(6)), 2.0)) is None  # another tuple: not resolved yet
