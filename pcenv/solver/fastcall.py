"""Calling a compiled numba function without its dispatcher's type resolution on every call.

A numba dispatcher finds the machine code for a call by computing the numba type of every
argument. For the modal kernel's arguments, named tuples of tens of arrays, that costs more than a
short call's work: 42 us per call of ``run_steps`` with the single environment's arguments and
86 us per call of the batch's ``run_batch`` (against 4 and 8 us through the compiled function's own
entry point), and it holds the GIL, so the threads of a batched step wait on each other's
dispatch. :class:`FastCall` resolves the types once and then calls the compiled overload directly
while the arguments keep their types: the same machine code, so the same bits.
"""

from __future__ import annotations

import threading

import numpy as np


def _fingerprint(args: tuple) -> tuple:
    """What fixes the numba types of ``args``: a tuple (a named tuple of arrays) by identity (it
    cannot change), an array by its dtype, dimensions and flags, anything else by its Python type."""
    out = []
    for a in args:
        if isinstance(a, tuple):
            out.append(id(a))
        elif isinstance(a, np.ndarray):
            f = a.flags
            out.append((a.dtype.num, a.ndim, f.c_contiguous, f.f_contiguous, f.writeable, f.aligned))
        else:
            out.append(type(a))
    return tuple(out)


class FastCall:
    """``FastCall(dispatcher)(*args)`` is ``dispatcher(*args)``, skipping the type resolution when
    the arguments have the fingerprint of an earlier resolved call (the named tuples are compared
    by identity and held, so their ids are not reused while they count; the last ``KEEP``
    fingerprints are kept: a batch of several catenaries alternates between its groups' arguments).
    Without JIT (``NUMBA_DISABLE_JIT=1``, a plain function) it calls the function."""

    KEEP = 16

    def __init__(self, dispatcher):
        self.dispatcher = dispatcher
        self._jit = hasattr(dispatcher, "overloads") and hasattr(dispatcher, "typeof_pyval")
        self._known: dict = {}  # fingerprint -> (the held tuple arguments, entry point)
        self._lock = threading.Lock()

    def __call__(self, *args):
        if not self._jit:
            return self.dispatcher(*args)
        key = _fingerprint(args)
        hit = self._known.get(key)
        if hit is not None:
            return hit[1](*args)
        return self._resolve(key, args)

    def bound(self, args: tuple):
        """A callable ``f(first, *args)`` equal to ``self(first, *args)`` for every ``first`` with the
        numba type of the first argument resolved here (a C-contiguous int64 vector: the rows of a
        batch), with the type resolution done once now, not at each call: for calls that differ
        only in their first argument (the chunks of one batched step). None where ``args`` have not
        been resolved by an earlier call (call ``self`` once first)."""
        if not self._jit:
            return self.dispatcher
        probe = np.zeros(1, dtype=np.int64)
        hit = self._known.get(_fingerprint((probe,) + tuple(args)))
        return None if hit is None else hit[1]

    def _resolve(self, key: tuple, args: tuple):
        d = self.dispatcher
        types = tuple(d.typeof_pyval(a) for a in args)
        cres = d.overloads.get(types)
        if cres is None:  # not compiled (or loaded from the disk cache) for these types yet
            out = d(*args)
            cres = d.overloads.get(types)
            if cres is not None:
                self._remember(key, args, cres.entry_point)
            return out
        self._remember(key, args, cres.entry_point)
        return cres.entry_point(*args)

    def _remember(self, key: tuple, args: tuple, entry) -> None:
        with self._lock:
            known = dict(self._known)  # (replaced whole: readers in other threads see one or the other)
            if len(known) >= self.KEEP:
                known.pop(next(iter(known)))
            known[key] = (tuple(a for a in args if isinstance(a, tuple)), entry)
            self._known = known
