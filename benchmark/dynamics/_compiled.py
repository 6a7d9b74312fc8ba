"""The compiled contact path: four contact kernels inside one equations-of-motion call.

When every contact model of a case offers a kernel (:mod:`contact_models.kernel`), one
equations-of-motion evaluation is one compiled call: wheel poses -> the four kernels ->
contact loads -> derivatives, with no Python object per wheel.

How the kernels get in (measured with Numba 0.68, see the notes below)
----------------------------------------------------------------------
The kernels come from outside (each model's ``kernel()``), so they are passed in as
**first-class function values**: each kernel dispatcher is compiled for the pose row, its
own ``data`` type and the patch buffer, and wrapped as a ``WrapperAddressProtocol`` object
(:func:`kernel_function`), whose Numba type is ``FunctionType(signature)``. The compiled
callers are specialised on that *signature* (types only), not on the kernel's identity,
so they are cached on disk (``cache=True``) across processes, and a change inside a
kernel's module needs no recompilation here (the kernel is called through its address).

The alternatives and why not:

* passing the dispatchers themselves as arguments: the caller is specialised on each
  dispatcher's identity (a per-process UUID), so ``cache=True`` misses in every new process
  and writes a new cache entry each time (measured: 0.6-0.8 s recompilation per process for
  a toy caller, growing ``__pycache__``);
* a generated wrapper module per kernel (kernels as globals, inlined): cacheable only by
  writing source files, and Numba's cache does not see a change in the kernel's module, so
  a stale kernel would run.

The price of the first-class call is one indirect call per kernel (~5 ns, measured; no
inlining across it) and ~8 us to enter a compiled caller from Python (the function values
are unboxed there): the integrator (:mod:`benchmark.dynamics._integrate`) therefore enters
once per chunk of steps, not once per evaluation.

Error reporting: compiled code does not raise; it returns a negative status and fills
``err`` = (kind, wheel, kernel code, 0), which :func:`describe_error` turns into a message.
"""

from __future__ import annotations

import contextlib
import math
import warnings

import numpy as np
from numba import njit

from contact_models import kernel as KL

from . import _kernels as K
from .base import WHEELS

__all__ = ["kernel_function", "dynamics_functions", "entry_point", "compile_lock", "quiet", "contact_all", "eom", "describe_error", "E_POSE", "E_KERNEL", "E_PATCHES", "E_NAN",
           "E_PENETRATION", "E_FORCE", "E_STEP"]

# error kinds (err[0])
E_POSE = 1          # a pose outside the range every contact model accepts (WheelRailPose.validate)
E_KERNEL = 2        # a kernel returned a negative code (err[2])
E_PATCHES = 3       # a kernel returned more patches than its buffer holds
E_NAN = 4           # NaN/inf in the state
E_PENETRATION = 5   # penetration beyond the divergence limit at an output sample
E_FORCE = 6         # contact force beyond the divergence limit at an output sample
E_STEP = 7          # the variable-step integrator's step fell below its minimum

# counters (int64 array): evaluations of the equations of motion, contact-kernel calls
C_RHS = 0
C_CONTACT = 1

_CACHE = True
#: compiled-only helpers: no CPython or C wrapper (for functions taking tuples of arrays and function
#: values the wrappers are most of the code to optimise, in every model's specialisation)
INNER = dict(cache=_CACHE, no_cpython_wrapper=True, no_cfunc_wrapper=True)
#: functions called from Python only (no C wrapper)
OUTER = dict(cache=_CACHE, no_cfunc_wrapper=True)
_WAP = None


def _wap_class():
    """The WrapperAddressProtocol subclass (created on first use: nothing is registered at import)."""
    global _WAP
    if _WAP is None:
        from numba import types
        from numba.core.types.function_type import CompileResultWAP
        from numba.extending import typeof_impl

        class KernelFunction(CompileResultWAP):
            """A compiled kernel overload as a first-class function value (its Numba type cached:
            the default ``typeof`` rebuilds the FunctionType on every call from Python)."""

            def __init__(self, cres):
                super().__init__(cres)
                self.ftype = types.FunctionType(cres.signature)

        @typeof_impl.register(KernelFunction)
        def _typeof_kernel_function(val, c):
            return val.ftype

        _WAP = KernelFunction
    return _WAP


def kernel_function(kernel: KL.CompiledKernel, pose_row: np.ndarray, out: np.ndarray):
    """``kernel.fn`` compiled for (pose row, ``kernel.data``, patch buffer) as a first-class function value.

    ``pose_row`` and ``out`` are examples of what the caller passes (a C-contiguous row of
    the pose array and a C-contiguous (rows, N_PATCH) block of the patch buffer).
    """
    from numba import typeof

    fn = kernel.fn
    if not hasattr(fn, "compile") or not hasattr(fn, "overloads"):
        raise TypeError(f"CompiledKernel.fn must be a numba.njit dispatcher, got {type(fn).__name__}")
    sig = (typeof(pose_row), typeof(kernel.data), typeof(out))
    with quiet():
        fn.compile(sig)
    return _wap_class()(fn.overloads[sig])


def dynamics_functions(sysa, bufs, y):
    """(wheel_poses, contact_loads, derivatives) of :mod:`benchmark.dynamics._kernels` as first-class
    function values for the argument types used here (``sysa = (P, sb0, cs0, ch, ckap, cth)``).

    The compiled callers call them through their address instead of linking them: Numba
    re-optimises every linked callee in each caller's final module, so linking the
    equations of motion into each model's specialised callers would re-optimise them once per
    caller and model (measured: ~8 s of compilation per model instead of ~2 s).
    """
    from numba import typeof

    P, sb0, cs0, ch, ckap, cth = sysa
    poses, frames, pat, npat, fw, susp, counters = bufs
    out = []
    with quiet():
        for fn, args in ((K.wheel_poses, (0.0, y, P, sb0, cs0, ch, ckap, cth, poses, frames)),
                         (K.contact_loads, (frames, pat, npat, fw)),
                         (K.derivatives, (0.0, y, P, sb0, cs0, ch, ckap, cth, fw, y, susp))):
            sig = tuple(typeof(a) for a in args)
            fn.compile(sig)
            out.append(_wap_class()(fn.overloads[sig]))
    return tuple(out)


@njit(**INNER)
def _pose_ok(row):
    """The checks of ``WheelRailPose.validate`` (contact_models.base._check_pose) on a pose row."""
    tot = 0.0
    for i in range(KL.SIDE):
        tot += row[i]
    return (math.isfinite(tot) and row[KL.RADIUS] > 0.0 and row[KL.SPEED] > 0.0 and abs(row[KL.ROLL]) <= 0.5
            and abs(row[KL.YAW]) <= 0.5 and abs(row[KL.LATERAL]) <= 0.2)


@njit(**INNER)
def all_wheels():
    """-1 (every wheel) as a plain int64: a constant argument would compile a second, literal, version."""
    return np.int64(-1)


@njit(**INNER)
def contact_all_(t, y, sysa, ka, bufs, only, err):
    """Poses of the four wheels at (t, y), then the kernel of each wheel (only wheel ``only`` if >= 0).

    Returns 0, or -1 with ``err`` filled. ``sysa = (P, sb0, cs0, ch, ckap, cth, fns)`` with ``fns``
    from :func:`dynamics_functions`; ``bufs = (poses, frames, pat, npat, fw, susp, counters)``;
    ``ka = (left kernel, leading-left data, right kernel, leading-right data, trailing-left data,
    trailing-right data)`` (each wheel its own data: its own work buffers and warm starts).
    """
    P, sb0, cs0, ch, ckap, cth, fns = sysa
    kf0, kd0, kf1, kd1, kd2, kd3 = ka
    poses, frames, pat, npat, fw, susp, counters = bufs
    fns[0](t, y, P, sb0, cs0, ch, ckap, cth, poses, frames)
    maxp = pat.shape[1]
    for w in range(4):
        if only >= 0 and w != only:
            continue
        row = poses[w]
        if not _pose_ok(row):
            err[0] = E_POSE
            err[1] = w
            return -1
        if w == 0:
            n = kf0(row, kd0, pat[w])
        elif w == 1:
            n = kf1(row, kd1, pat[w])
        elif w == 2:
            n = kf0(row, kd2, pat[w])
        else:
            n = kf1(row, kd3, pat[w])
        counters[C_CONTACT] += 1
        if n < 0:
            err[0] = E_KERNEL
            err[1] = w
            err[2] = n
            return -1
        if n > maxp:
            err[0] = E_PATCHES
            err[1] = w
            err[2] = n
            return -1
        npat[w] = n
    return 0


@njit(**INNER)
def eom_(t, y, sysa, ka, bufs, err, dy):
    """dy/dt at (t, y) into ``dy``: poses, four kernels, contact loads, derivatives. Returns 0 or -1 (``err``)."""
    P, sb0, cs0, ch, ckap, cth, fns = sysa
    poses, frames, pat, npat, fw, susp, counters = bufs
    counters[C_RHS] += 1
    code = contact_all_(t, y, sysa, ka, bufs, all_wheels(), err)
    if code < 0:
        return code
    fns[1](frames, pat, npat, fw)
    fns[2](t, y, P, sb0, cs0, ch, ckap, cth, fw, dy, susp)
    return 0


@njit(**OUTER)
def contact_all(t, y, sysa, ka, bufs, only, err):
    """:func:`contact_all_` callable from Python."""
    return contact_all_(t, y, sysa, ka, bufs, only, err)


@njit(**OUTER)
def eom(t, y, sysa, ka, bufs, err, dy):
    """:func:`eom_` callable from Python."""
    return eom_(t, y, sysa, ka, bufs, err, dy)


def entry_point(dispatcher, args, literal=()):
    """The compiled entry of ``dispatcher`` for ``args`` (compiled or loaded from the cache now).

    Calling it skips the dispatcher's type resolution of the arguments, which costs ~80 us
    for the tuples of arrays and function values passed here (the entry costs ~7 us).
    Arguments at the positions in ``literal`` are compiled as constants (``numba.literally``).
    """
    from numba import typeof, types

    with quiet():
        sig = tuple(types.literal(a) if i in literal else typeof(a) for i, a in enumerate(args))
        if sig not in dispatcher.overloads:
            with compile_lock(dispatcher):
                dispatcher.compile(sig)
    return dispatcher.overloads[sig].entry_point


@contextlib.contextmanager
def compile_lock(dispatcher):
    """One process at a time compiles ``dispatcher`` (an exclusive ``flock`` beside its Numba cache files).

    Every model's kernel data has the same type (:mod:`contact_models.arena`), so the cases of a matrix share
    these entries: the first case of each worker would otherwise compile them at the same time on a cold
    cache (~10 s each); with the lock the second waits for the first and loads its cache entry (Numba reads
    the cache index again on every compile). No lock where ``fcntl`` or the cache folder is missing."""
    import os

    try:
        import fcntl
        folder = dispatcher._cache._cache_path
        os.makedirs(folder, exist_ok=True)
        fd = os.open(os.path.join(folder, f"{dispatcher.py_func.__qualname__}.lock"), os.O_CREAT | os.O_RDWR, 0o644)
    except (ImportError, AttributeError, OSError):
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)          # releases the lock


@contextlib.contextmanager
def quiet():
    """Silence Numba's "first-class function type feature is experimental" warning while compiling."""
    from numba.core.errors import NumbaExperimentalFeatureWarning

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=NumbaExperimentalFeatureWarning)
        yield


def describe_error(err, kernels, poses) -> str:
    """The message for an error filled by the compiled code (kernels: per wheel, CompiledKernel)."""
    kind, w, code = int(err[0]), int(err[1]), int(err[2])
    wheel = " ".join(WHEELS[w]) + " wheel"
    row = poses[w]
    where = f"(s = {row[KL.S]:.4f} m, lateral = {row[KL.LATERAL] * 1e3:.3f} mm)"
    if kind == E_POSE:
        from contact_models import PoseError
        from contact_models.types import WheelRailPose

        pose = WheelRailPose(**{name: float(row[i]) for i, name in enumerate(KL.POSE_COLUMNS[:KL.SIDE])},
                             side="right" if row[KL.SIDE] == 1.0 else "left")
        try:
            pose.validate()
        except PoseError as exc:
            return f"{wheel}: {exc}"
        return f"{wheel}: invalid pose {where}"
    if kind == E_KERNEL:
        msg = kernels[w].errors.get(code, f"kernel error code {code}")
        return f"{wheel}: {msg} {where}"
    if kind == E_PATCHES:
        return f"{wheel}: the kernel wrote {code} patches, more than its buffer holds {where}"
    return f"{wheel}: compiled error kind {kind}, code {code}"
