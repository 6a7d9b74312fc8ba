"""The compiled contract, beside the object one.

Every contact model meets the object contract (``evaluate(pose) -> ContactResult``). A
model may also offer a **kernel**: a Numba-compiled function that evaluates one wheel
from a flat pose row into a flat patch buffer, with the row layouts defined here, once.
When every model of a case has a kernel, the dynamics evaluates all four wheels inside
one compiled call per equations-of-motion evaluation, without a Python object per wheel.

The kernel
----------
::

    n = fn(pose, data, out)

``pose``
    float64 array of length :data:`N_POSE`, columns :data:`POSE_COLUMNS` (the
    :class:`~contact_models.types.WheelRailPose` fields in order, then ``side``:
    0.0 left, 1.0 right). ``pose[S]`` is the wheel centre's track coordinate: a kernel
    that holds the rail along s (in ``data``) can look at the rail at ``s + x`` inside
    the patch, so 3-D contact on a crossing nose fits this signature.
``data``
    whatever the model packed once in ``prepare`` (a tuple of NumPy arrays and
    scalars: parameters, tables, work buffers), opaque to the caller. The built-in
    kernels pass an arena (:mod:`contact_models.arena`: ``(F, G, I, H)``, one buffer
    per dtype and a header), the same type for every model, so that the compiled
    callers compile once for all of them and quickly.
``out``
    float64 array ``(max_patches, N_PATCH)``; row ``k`` receives patch ``k`` in the
    columns :data:`PATCH_COLUMNS` (every scalar field of
    :class:`~contact_models.types.ContactPatch`, SI, forces on the wheel in the pose's
    contact frame). Columns a model does not know are NaN (``A``, ``B``, ``PMAX``).
``n``
    the number of patches written (0 = no contact), or a negative error code that
    :attr:`CompiledKernel.errors` translates (e.g. a pose outside a table).

A kernel must be deterministic and must not allocate per call on the hot path; it may
keep work buffers inside ``data`` (one model instance per thread, as for the object path).
It writes at most ``out.shape[0]`` rows and returns an error code when a wheel has more
patches than that (never drops one silently). A model that can repair an error on the host
(voco-like tabulates a lateral range it lacks) offers :attr:`CompiledKernel.recover`.
:func:`call_repeatedly` times a kernel as a compiled caller sees it (benchmarks).

The object path stays the reference for plugins: a model without a kernel returns None
from :meth:`~contact_models.base.ContactModel.kernel` and runs through ``evaluate``.
:func:`contact_models.testing.check_kernel_matches_object` holds a kernel equal to its
model's ``evaluate`` (1e-9 relative) on the conformance geometries.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

__all__ = ["POSE_COLUMNS", "N_POSE", "PATCH_COLUMNS", "N_PATCH", "CompiledKernel", "KernelError", "pose_row",
           "patches_from_rows", "run_kernel", "call_repeatedly"] + [
    "S", "LATERAL", "VERTICAL", "ROLL", "YAW", "LATERAL_RATE", "VERTICAL_RATE", "ROLL_RATE", "YAW_RATE", "SPEED",
    "SPIN", "RADIUS", "SIDE",
    "Y_WHEEL", "Y_RAIL", "Z_RAIL", "DX", "ANGLE", "PEN", "PEN_RATE", "AREA", "N", "XI", "ETA", "PHI", "FX", "FY",
    "MZ", "A", "B", "PMAX"]

#: Pose row columns: the WheelRailPose fields in order, then side (0 left, 1 right).
POSE_COLUMNS = ("s", "lateral", "vertical", "roll", "yaw", "lateral_rate", "vertical_rate", "roll_rate",
                "yaw_rate", "speed", "spin", "radius", "side")
(S, LATERAL, VERTICAL, ROLL, YAW, LATERAL_RATE, VERTICAL_RATE, ROLL_RATE, YAW_RATE, SPEED, SPIN, RADIUS,
 SIDE) = range(len(POSE_COLUMNS))
N_POSE = len(POSE_COLUMNS)

#: Patch row columns: the scalar ContactPatch fields, in this order.
PATCH_COLUMNS = ("y_wheel", "y_rail", "z_rail", "dx", "contact_angle", "penetration", "penetration_rate", "area",
                 "normal_force", "creepage_x", "creepage_y", "spin_creepage", "creep_force_x", "creep_force_y",
                 "spin_moment", "a", "b", "max_pressure")
(Y_WHEEL, Y_RAIL, Z_RAIL, DX, ANGLE, PEN, PEN_RATE, AREA, N, XI, ETA, PHI, FX, FY, MZ, A, B,
 PMAX) = range(len(PATCH_COLUMNS))
N_PATCH = len(PATCH_COLUMNS)


class KernelError(RuntimeError):
    """A kernel returned an error code (translated by :attr:`CompiledKernel.errors`)."""

    def __init__(self, code: int, message: str):
        self.code = code
        super().__init__(message)


@dataclass(frozen=True)
class CompiledKernel:
    """A prepared model's compiled evaluation (see the module docstring).

    Attributes
    ----------
    fn : numba dispatcher
        ``n = fn(pose, data, out)``.
    data : tuple
        The packed parameters, tables and work buffers, passed to every call.
    max_patches : int
        Rows ``out`` must have.
    errors : mapping of int to str
        Negative return codes and what they mean (a message naming the cause).
    error_type : callable
        Exception class raised for an error code on the host side (default
        :class:`~contact_models.types.PoseError` for pose codes, see :func:`run_kernel`).
    recover : callable or None
        ``recover(code, pose_row) -> CompiledKernel | None``: a model that can repair the cause of
        an error code on the host (voco-like tabulates a lateral range it did not have) returns a
        new kernel to retry the call with, and to use from then on; None (or no hook): raise.
    """

    fn: Callable
    data: tuple
    max_patches: int = 8
    errors: Mapping[int, str] = field(default_factory=dict)
    error_type: Any = None
    recover: Callable | None = None

    def raise_for(self, code: int, pose: np.ndarray | None = None) -> None:
        """Raise the error that return code ``code`` stands for."""
        from .types import PoseError
        msg = self.errors.get(int(code), f"kernel error code {int(code)}")
        if pose is not None:
            msg = f"{msg} (s = {pose[S]:.4f} m, lateral = {pose[LATERAL] * 1e3:.3f} mm)"
        raise (self.error_type or PoseError)(msg)


def pose_row(pose, out: np.ndarray | None = None) -> np.ndarray:
    """The pose row of a :class:`~contact_models.types.WheelRailPose`."""
    row = np.empty(N_POSE) if out is None else out
    for i, name in enumerate(POSE_COLUMNS[:-1]):
        row[i] = getattr(pose, name)
    row[SIDE] = 1.0 if pose.side == "right" else 0.0
    return row


def patches_from_rows(rows: np.ndarray, n: int, **extras) -> tuple:
    """``ContactPatch`` objects from the first ``n`` rows of a patch buffer.

    ``extras`` maps a ContactPatch field (``outline``, ``pressure``) to a sequence of
    per-patch values (the object path may attach what the buffer does not carry).
    """
    from .types import ContactPatch
    n = int(n)
    vals = rows[:n].tolist()          # PATCH_COLUMNS are ContactPatch's first fields, in its order
    if not extras:
        return tuple(ContactPatch(*v) for v in vals)
    return tuple(ContactPatch(*v, **{name: seq[k] for name, seq in extras.items()}) for k, v in enumerate(vals))


def run_kernel(kernel: CompiledKernel, pose, out: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """Evaluate ``kernel`` for one pose from Python (tests, the object path, static sweeps).

    Returns the patch buffer and the number of patches; raises for an error code that
    :attr:`CompiledKernel.recover` does not repair (a repaired kernel serves this call only: ask the
    model for its kernel again to keep it).
    """
    row = pose if isinstance(pose, np.ndarray) else pose_row(pose)
    buf = np.full((kernel.max_patches, N_PATCH), math.nan) if out is None else out
    n = int(kernel.fn(row, kernel.data, buf))
    if n < 0 and kernel.recover is not None:
        again = kernel.recover(n, row)
        if again is not None:
            kernel = again
            n = int(kernel.fn(row, kernel.data, buf))
    if n < 0:
        kernel.raise_for(n, row)
    return buf, n


def call_repeatedly(kernel: CompiledKernel, row: np.ndarray, out: np.ndarray, n: int) -> int:
    """Call ``kernel.fn(row, kernel.data, out)`` n times inside one compiled loop (for benchmarks: the
    per-call cost of a kernel as a compiled caller sees it, without Python's dispatch). Returns the
    last call's result."""
    return _repeat(kernel.fn, row, kernel.data, out, int(n))


def _make_repeat():
    import numba

    # not cached: a cached function taking another dispatcher as an argument keeps stale specialisations when
    # that function's argument types change (numba/numba#9348: KeyError / ReferenceError on the next run)
    @numba.njit(cache=False)
    def repeat(fn, row, data, out, n):  # pragma: no cover - compiled
        k = 0
        for _ in range(n):
            k = fn(row, data, out)
        return k

    return repeat


class _Lazy:
    """The compiled loop of :func:`call_repeatedly`, built on first use (no work at import time)."""

    fn = None

    def __call__(self, *args):
        if _Lazy.fn is None:
            _Lazy.fn = _make_repeat()
        return _Lazy.fn(*args)


_repeat = _Lazy()
