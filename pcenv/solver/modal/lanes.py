"""Four float64 lanes as one value in compiled code (numba): explicit vector arithmetic for the modal
kernel's sums over the modes, without fast-math.

A reduction loop vectorises only if the compiler may reassociate the sum (fast-math), and then it
picks the order of the additions by the context it compiles the loop in: a function compiled in the
process, loaded from numba's disk cache, or inlined into another kernel may give other last bits
(docs/benchmarks.md, "Fast-math and the disk cache"). Here the order is in the source instead:
:func:`load4` reads entries k..k+3 of a 1-D float64 array into one ``Vec4`` (an LLVM
``<4 x double>``), ``+``, ``-``, ``*`` and unary ``-`` act lane by lane with IEEE semantics (no
contraction into fused multiply-adds), :func:`hsum4` adds the lanes as (l0 + l1) + (l2 + l3). A sum
written with them has one order, whatever the compiler does, and still runs in vector registers.

Arrays of any layout are accepted: a C-contiguous one is read and written with one vector access,
another entry by entry. Indices are not checked: the caller keeps k + 3 inside the array."""

from __future__ import annotations

import operator

from llvmlite import ir
from numba import types
from numba.core import cgutils, config
from numba.core.typing.templates import signature
from numba.extending import intrinsic, models, overload, register_model

_F64X4 = ir.VectorType(ir.DoubleType(), 4)
_I32 = ir.IntType(32)


class Vec4Type(types.Type):
    """Four float64 lanes (compiled code only)."""

    def __init__(self):
        super().__init__(name="Vec4")


vec4 = Vec4Type()


@register_model(Vec4Type)
class _Vec4Model(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, _F64X4)


def _is_f64_vector(arr) -> bool:
    return isinstance(arr, types.Array) and arr.ndim == 1 and arr.dtype == types.float64


def _item_ptr(context, builder, aty, arr, k):
    ary = context.make_array(aty)(context, builder, arr)
    return cgutils.get_item_pointer2(context, builder, ary.data, cgutils.unpack_tuple(builder, ary.shape),
                                     cgutils.unpack_tuple(builder, ary.strides), aty.layout, [k],
                                     wraparound=False, boundscheck=False)


def _offset(builder, k, i):
    return builder.add(k, ir.Constant(k.type, i))


@intrinsic
def load4(typingctx, arr, k):
    """Entries k, k+1, k+2, k+3 of a 1-D float64 array as a Vec4."""
    if not (_is_f64_vector(arr) and isinstance(k, types.Integer)):
        return None

    def codegen(context, builder, sig, args):
        aty, (a, kv) = sig.args[0], args
        kv = context.cast(builder, kv, sig.args[1], types.intp)
        if aty.layout == "C":
            return builder.load(builder.bitcast(_item_ptr(context, builder, aty, a, kv), _F64X4.as_pointer()), align=8)
        v = ir.Constant(_F64X4, ir.Undefined)
        for i in range(4):
            x = builder.load(_item_ptr(context, builder, aty, a, _offset(builder, kv, i)))
            v = builder.insert_element(v, x, ir.Constant(_I32, i))
        return v

    return signature(vec4, arr, k), codegen


@intrinsic
def store4(typingctx, arr, k, v):
    """Write a Vec4 into entries k..k+3 of a 1-D float64 array."""
    if not (_is_f64_vector(arr) and arr.mutable and isinstance(k, types.Integer) and isinstance(v, Vec4Type)):
        return None

    def codegen(context, builder, sig, args):
        aty, (a, kv, vv) = sig.args[0], args
        kv = context.cast(builder, kv, sig.args[1], types.intp)
        if aty.layout == "C":
            builder.store(vv, builder.bitcast(_item_ptr(context, builder, aty, a, kv), _F64X4.as_pointer()), align=8)
        else:
            for i in range(4):
                builder.store(builder.extract_element(vv, ir.Constant(_I32, i)),
                              _item_ptr(context, builder, aty, a, _offset(builder, kv, i)))
        return context.get_dummy_value()

    return signature(types.none, arr, k, v), codegen


@intrinsic
def splat4(typingctx, x):
    """A Vec4 with x in every lane."""
    if not isinstance(x, (types.Float, types.Integer)):
        return None

    def codegen(context, builder, sig, args):
        xv = context.cast(builder, args[0], sig.args[0], types.float64)
        v = ir.Constant(_F64X4, ir.Undefined)
        for i in range(4):
            v = builder.insert_element(v, xv, ir.Constant(_I32, i))
        return v

    return signature(vec4, x), codegen


@intrinsic
def hsum4(typingctx, v):
    """The lanes' sum, (l0 + l1) + (l2 + l3)."""
    if not isinstance(v, Vec4Type):
        return None

    def codegen(context, builder, sig, args):
        e = [builder.extract_element(args[0], ir.Constant(_I32, i)) for i in range(4)]
        return builder.fadd(builder.fadd(e[0], e[1]), builder.fadd(e[2], e[3]))

    return signature(types.float64, v), codegen


def _lanewise(op_name):
    @intrinsic
    def op(typingctx, a, b):
        if not (isinstance(a, Vec4Type) and isinstance(b, Vec4Type)):
            return None

        def codegen(context, builder, sig, args):
            return getattr(builder, op_name)(args[0], args[1])

        return signature(vec4, a, b), codegen

    return op


_vadd, _vsub, _vmul = _lanewise("fadd"), _lanewise("fsub"), _lanewise("fmul")


@intrinsic
def _vneg(typingctx, a):
    if not isinstance(a, Vec4Type):
        return None

    def codegen(context, builder, sig, args):
        return builder.fneg(args[0])

    return signature(vec4, a), codegen


def _binary_overload(fn):
    def impl(a, b):
        if isinstance(a, Vec4Type) and isinstance(b, Vec4Type):
            return lambda a, b: fn(a, b)
        return None

    return impl


for _op, _fn in ((operator.add, _vadd), (operator.sub, _vsub), (operator.mul, _vmul)):
    overload(_op)(_binary_overload(_fn))


@overload(operator.neg)
def _neg_overload(a):
    if isinstance(a, Vec4Type):
        return lambda a: _vneg(a)
    return None


class _PyVec4(tuple):
    """The pure-Python Vec4 (NUMBA_DISABLE_JIT=1): the same arithmetic, lane by lane, on floats."""

    __slots__ = ()

    def __add__(self, o):
        return _PyVec4((self[0] + o[0], self[1] + o[1], self[2] + o[2], self[3] + o[3]))

    def __sub__(self, o):
        return _PyVec4((self[0] - o[0], self[1] - o[1], self[2] - o[2], self[3] - o[3]))

    def __mul__(self, o):
        return _PyVec4((self[0] * o[0], self[1] * o[1], self[2] * o[2], self[3] * o[3]))

    def __neg__(self):
        return _PyVec4((-self[0], -self[1], -self[2], -self[3]))


if config.DISABLE_JIT:  # intrinsics cannot run as Python: plain functions with the same results

    def load4(arr, k):  # noqa: F811
        return _PyVec4((float(arr[k]), float(arr[k + 1]), float(arr[k + 2]), float(arr[k + 3])))

    def store4(arr, k, v):  # noqa: F811
        arr[k], arr[k + 1], arr[k + 2], arr[k + 3] = v

    def splat4(x):  # noqa: F811
        x = float(x)
        return _PyVec4((x, x, x, x))

    def hsum4(v):  # noqa: F811
        return (v[0] + v[1]) + (v[2] + v[3])
