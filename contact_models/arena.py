"""A kernel's data in four arrays: the compact form of :mod:`contact_models.kernel`'s ``data``.

A model packs its parameters, tables and work buffers as a tree of tuples (NumPy float64, float32
and int64 arrays, Python floats and ints). Passed as it is, that tree is a Numba tuple of 25-70
array structs, and every compiled function that carries it (the dynamics' integrator carries four,
one per wheel, through every equations-of-motion evaluation) compiles for it: the compile time of
those callers grows faster than linearly with the number of arrays (measured with Numba 0.68: a
three-function caller chain of four kernels takes 0.3 s to compile for 2 arrays per wheel, 1.3 s for
16 and 9.5 s for 64; the mubodyn-like integrator ~33 s for its 68).

:func:`arena` copies the tree's leaves into one float64 buffer ``F``, one float32 buffer ``G`` and
one int64 buffer ``I`` and describes them in a header ``H``; the kernel's ``data`` is
``(F, G, I, H)``, the same Numba type for every model, so the callers compile once for all of them.
The kernel rebuilds the tree it needs at its top with the accessors below (views into the buffers:
no copy, no allocation, no check; inlined), the view of each building block's packed form next to its
packer (:func:`~contact_models.geometry.rail_track.track_view` beside ``pack_rail``, and so on).
Measured per call (pytest-benchmark, Run 1): within 0-4 % of the tuple it replaces.

The leaves are numbered depth first; leaf ``k`` has header row ``H[k] = (offset, size, ndim,
shape[0], ..., shape[4])``. :attr:`Arena.tree` is the same tree as views into the buffers, for
the host (a model that reads a kernel's work buffers after a call). Tests hold every kernel's
rebuilt tree equal to its packed one (``tests/contact_models/test_arena.py``).
"""

from __future__ import annotations

import numba
import numpy as np
from numba.core import cgutils, types
from numba.core.imputils import impl_ret_borrowed
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

__all__ = ["Arena", "arena", "f1", "f2", "f3", "f5", "g1", "i1", "i2", "fs", "iv", "N_HEADER"]

#: Columns of a header row: offset, size, ndim, shape (up to 5 dimensions).
N_HEADER = 8
_MAX_NDIM = 5
_ALIGN = 8          # each array leaf starts on a multiple of 8 elements of its buffer


_BUF = {"f": 0, "g": 1, "i": 2}      # the leaf kinds' buffers in data


class Arena:
    """A packed tree: ``data = (F, G, I, H)`` for the kernel, ``tree`` the same leaves as views for the host.

    Copies and pickles keep the two together (``tree`` is rebuilt on the copied buffers: a kernel's
    work buffers written through ``data`` are what the host reads through ``tree``)."""

    __slots__ = ("data", "tree", "_spec")

    def __init__(self, data: tuple, spec: tuple):
        self.data = data
        self._spec = spec            # the tree with each array leaf replaced by its kind ('f', 'g', 'i')
        leaf = iter(range(data[3].shape[0]))
        self.tree = _views(data, spec, leaf)

    def __reduce__(self):
        return (Arena, (self.data, self._spec))


def _views(data, spec, leaf):
    H = data[3]
    out = []
    for e in spec:
        if isinstance(e, tuple):
            out.append(_views(data, e, leaf))
            continue
        k = next(leaf)
        if isinstance(e, str):
            off, size, ndim = (int(v) for v in H[k, :3])
            out.append(data[_BUF[e]][off:off + size].reshape(tuple(int(d) for d in H[k, 3:3 + ndim])))
        else:
            out.append(e)
    return tuple(out)


def _leaves(tree, out: list) -> None:
    for x in tree:
        if isinstance(x, tuple):
            _leaves(x, out)
        else:
            out.append(x)


def _kind(x) -> str:
    """The buffer of a leaf ('f' float64, 'g' float32, 'i' int64); raises for a leaf the arena does not hold."""
    if isinstance(x, np.ndarray):
        kind = {np.dtype(np.float64): "f", np.dtype(np.float32): "g", np.dtype(np.int64): "i"}.get(x.dtype)
        if kind is None:
            raise TypeError(f"arena: array leaves must be float64, float32 or int64, got {x.dtype}")
        return kind
    if isinstance(x, (bool, np.bool_)):
        raise TypeError("arena: a bool leaf is ambiguous (pack it as an int or a float)")
    if isinstance(x, (int, np.integer)):
        return "i"
    if isinstance(x, (float, np.floating)):
        return "f"
    raise TypeError(f"arena: leaves must be float64/int64 arrays or Python numbers, got {type(x).__name__}")


def arena(tree: tuple) -> Arena:
    """Pack ``tree`` (nested tuples of float64/float32/int64 arrays and Python numbers) into ``(F, G, I, H)``."""
    leaves: list = []
    _leaves(tree, leaves)
    kinds = [_kind(x) for x in leaves]
    H = np.zeros((max(len(leaves), 1), N_HEADER), dtype=np.int64)
    ends = {"f": 0, "g": 0, "i": 0}
    for k, (x, kind) in enumerate(zip(leaves, kinds)):
        if isinstance(x, np.ndarray):
            if x.ndim > _MAX_NDIM:
                raise TypeError(f"arena: at most {_MAX_NDIM} dimensions, got {x.ndim}")
            off = -(-ends[kind] // _ALIGN) * _ALIGN
            H[k, :3] = off, x.size, x.ndim
            H[k, 3:3 + x.ndim] = x.shape
            ends[kind] = off + x.size
        else:
            H[k, :3] = ends[kind], 1, 0
            ends[kind] += 1
    bufs = (np.zeros(max(ends["f"], 1)), np.zeros(max(ends["g"], 1), dtype=np.float32),
            np.zeros(max(ends["i"], 1), dtype=np.int64))
    for k, (x, kind) in enumerate(zip(leaves, kinds)):
        off, size = int(H[k, 0]), int(H[k, 1])
        bufs[_BUF[kind]][off:off + size] = np.ravel(x) if isinstance(x, np.ndarray) else x
    it = iter(zip(leaves, kinds))

    def spec(t):   # the tree's structure, array leaves as their kind, scalars as Python numbers
        out = []
        for e in t:
            if isinstance(e, tuple):
                out.append(spec(e))
                continue
            x, kind = next(it)
            out.append(kind if isinstance(x, np.ndarray) else (float(x) if kind == "f" else int(x)))
        return tuple(out)

    return Arena((*bufs, H), spec(tree))


# -- compiled accessors (inlined into the kernel that unpacks) -----------------------------------------------
@intrinsic
def _view(typingctx, buf, offset, shape):
    """The C-contiguous ``shape`` view of the 1-D C array ``buf`` from element ``offset`` (unchecked: the
    header written by :func:`arena` is right by construction). ``buf[o:o + n].reshape(shape)`` costs an
    external call per view in Numba (``numba_attempt_nocopy_reshape``), ~10-20 ns; a kernel unpacks 25-70
    views per call."""
    if not (isinstance(buf, types.Array) and buf.ndim == 1 and buf.layout == "C"
            and isinstance(shape, types.UniTuple) and isinstance(shape.dtype, types.Integer)):
        return None
    ndim = shape.count
    retty = buf.copy(ndim=ndim, layout="C")

    def codegen(context, builder, sig, args):
        src = make_array(sig.args[0])(context, builder, args[0])
        intp = context.get_value_type(types.intp)
        dims = [builder.sext(d, intp) if d.type.width < intp.width else d
                for d in cgutils.unpack_tuple(builder, args[2], ndim)]
        itemsize = context.get_constant(types.intp, context.get_abi_sizeof(context.get_data_type(buf.dtype)))
        strides = [itemsize]
        for d in reversed(dims[1:]):
            strides.insert(0, builder.mul(strides[0], d))
        out = make_array(retty)(context, builder)
        populate_array(out, data=cgutils.gep_inbounds(builder, src.data, args[1]), shape=dims, strides=strides,
                       itemsize=itemsize, meminfo=src.meminfo, parent=src.parent)
        return impl_ret_borrowed(context, builder, retty, out._getvalue())

    return retty(buf, offset, shape), codegen


_ACC = dict(cache=True, inline="always", error_model="numpy")


@numba.njit(**_ACC)
def f1(F, H, k):  # pragma: no cover - compiled
    """Float leaf k, 1-D."""
    return _view(F, H[k, 0], (H[k, 3],))


@numba.njit(**_ACC)
def f2(F, H, k):  # pragma: no cover - compiled
    """Float leaf k, 2-D."""
    return _view(F, H[k, 0], (H[k, 3], H[k, 4]))


@numba.njit(**_ACC)
def f3(F, H, k):  # pragma: no cover - compiled
    """Float leaf k, 3-D."""
    return _view(F, H[k, 0], (H[k, 3], H[k, 4], H[k, 5]))


@numba.njit(**_ACC)
def f5(F, H, k):  # pragma: no cover - compiled
    """Float leaf k, 5-D."""
    return _view(F, H[k, 0], (H[k, 3], H[k, 4], H[k, 5], H[k, 6], H[k, 7]))


@numba.njit(**_ACC)
def g1(G, H, k):  # pragma: no cover - compiled
    """Float32 leaf k, 1-D."""
    return _view(G, H[k, 0], (H[k, 3],))


@numba.njit(**_ACC)
def i1(I, H, k):  # pragma: no cover - compiled
    """Int leaf k, 1-D."""
    return _view(I, H[k, 0], (H[k, 3],))


@numba.njit(**_ACC)
def i2(I, H, k):  # pragma: no cover - compiled
    """Int leaf k, 2-D."""
    return _view(I, H[k, 0], (H[k, 3], H[k, 4]))


@numba.njit(**_ACC)
def fs(F, H, k):  # pragma: no cover - compiled
    """Float scalar leaf k."""
    return F[H[k, 0]]


@numba.njit(**_ACC)
def iv(I, H, k):  # pragma: no cover - compiled
    """Int scalar leaf k."""
    return I[H[k, 0]]
