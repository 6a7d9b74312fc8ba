"""The static contact-sweep comparison of ``wrbench run``, into ``DIR/sweeps/``.

Computed once after the matrix (never beside it: an extra process competing for the cores
would inflate the cases' computing time per simulated second, Table 1), in its own process
(:class:`SweepJob`), which computes the pieces (each model sweep per run, the half-space
reference per run and wheel, the creep curves per model and pose) in a pool of one forked
process per core; kept like a finished case when its inputs (:func:`sweep_key`) are
unchanged. Errors are recorded in the sweeps manifest, never fatal. The report draws the
figures from ``sweep.parquet``.

The creep characterisation (``creep.parquet``): :func:`contact_models.creep_curves.compare_creep` of every
selected model with creep forces, and of the ``halfspace`` reference when it is part of the sweep, on the
Run 1 profiles (left wheel) at two poses: centred (shift 0) and flange contact (the first shift of the
models' sweep at which every model's main patch is on the flange, :func:`~contact_models.creep_curves.flange_shift`).
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
import traceback
from typing import Any, Callable, Sequence

from .case import utc_now
from .manifest import package_versions
from .store import ResultStore, StoreError, atomic_write_bytes, atomic_write_parquet, json_safe

__all__ = ["SWEEP_RUNS", "REFERENCE_SWEEP_SHIFTS", "CREEP_RUN", "run_sweeps", "sweep_key", "SweepJob",
           "previous_sweeps"]

SWEEP_RUNS = ("run1", "run2")
#: lateral shifts [m] of the half-space reference in the sweep (it costs ~20 s per shift and run)
REFERENCE_SWEEP_SHIFTS = (-0.008, -0.004, 0.0, 0.004, 0.008)
#: the run whose profiles the creep curves are computed on (the paper's Run 1 at its static load)
CREEP_RUN = "run1"
#: the wheel load of the sweeps and the creep curves [N] (compare_models' default: the paper's static load)
SWEEP_LOAD = 54.5e3


def run_sweeps(store: ResultStore, models: Sequence[str], *, registry,
               log: Callable[[str], None] = print, reference_shifts: Sequence[float] | None = REFERENCE_SWEEP_SHIFTS,
               runs: Sequence[str] = SWEEP_RUNS, key: str | None = None, jobs: int = 1) -> str | None:
    """The static contact-sweep comparison on the Run 1 and Run 2 profiles into ``DIR/sweeps/``.

    The selected models use compare_models' default shifts; the ``halfspace`` reference (when
    registered and ``reference_shifts`` is not empty) a coarser grid. Writes ``sweep.parquet``,
    ``sweep.csv`` and ``manifest.json`` (status, error). Returns the error text or None; never raises.

    ``jobs`` > 1 computes the pieces (each model sweep per run, the reference per run and wheel, the creep
    curves per model and pose) in that many forked processes; every piece is computed exactly as in one
    process (each prepares its own models), and the tables are assembled in the same order, so the files are
    the same for any ``jobs``.
    """
    import numpy as np

    t0 = time.perf_counter()
    models = [m for m in models if m != "halfspace"]
    with_ref = "halfspace" in registry and bool(reference_shifts)
    record: dict[str, Any] = {"models": models + (["halfspace"] if with_ref else []), "runs": list(runs),
                              "reference_shifts_m": list(reference_shifts or []), "status": "failed", "error": None,
                              "tables": [], "started_utc": utc_now(), "sweep_key": key}
    pieces = None
    try:
        from scenarios.sweep_setup import track_setups
        setups = track_setups(runs)
        pieces = _Pieces(jobs, registry=registry, setups=setups, models=models,
                         shifts=np.asarray(reference_shifts or (), float))
        _sweep_and_creep(store, pieces, models, runs, with_ref, record)
        record["status"] = "ok"
    except Exception as exc:  # noqa: BLE001
        record["error"] = f"{type(exc).__name__}: {exc}"
        record["traceback"] = traceback.format_exc(limit=10)
        log(f"static contact sweeps failed (recorded in {store.sweeps_dir}): {record['error']}")
    finally:
        if pieces is not None:
            pieces.close()
    record["wall_time_s"] = time.perf_counter() - t0
    try:
        store.write_sweeps_manifest(record)
    except OSError as exc:
        log(f"could not write the sweeps manifest: {exc}")
    return record["error"]


def _sweep_and_creep(store: ResultStore, pieces: _Pieces, models, runs, with_ref: bool, record: dict) -> None:
    """Submit the pieces, then assemble and write. Order of submission (it only matters with processes): the
    models on the creep run (the creep curves wait for its flange pose), the reference (most of the time; Run 2's
    sharp edge costs most, so the last run first), the creep curves, the rest."""
    import pandas as pd

    first = [CREEP_RUN] if CREEP_RUN in runs else []
    mod = {run: pieces.submit(_models_piece, run) for run in first}
    ref_keys = [(run, side) for run in runs for side in _SIDES] if with_ref else []
    ref = {k: pieces.submit(_reference_piece, *k) for k in reversed(ref_keys)}
    creep = _submit_creep(pieces, models, mod[CREEP_RUN], record) if first else None
    mod.update({run: pieces.submit(_models_piece, run) for run in runs if run not in mod})
    frames = [mod[run].result() for run in runs]
    if with_ref:
        try:
            frames += [ref[k].result() for k in ref_keys]
        except Exception as exc:  # noqa: BLE001 - the models' sweep is still worth showing
            record["reference_error"] = f"{type(exc).__name__}: {exc}"
            frames = frames[:len(runs)]
    df = pd.concat(frames, ignore_index=True)
    atomic_write_parquet(store.sweeps_dir / "sweep.parquet", df)
    atomic_write_bytes(store.sweeps_dir / "sweep.csv", df.to_csv(index=False).encode())
    record["tables"].append({"run": ",".join(runs), "file": "sweep.parquet", "rows": len(df)})
    if creep is not None:
        _write_creep(store, creep, record)


def _submit_creep(pieces: _Pieces, models, models_sweep, record: dict):
    """The creep characterisation's pieces (one per model and pose), or None (then ``record["creep_error"]``
    says why when it failed)."""
    sweep = models_sweep.result()          # its failure fails the sweeps (raised here)
    try:
        from contact_models import creep_curves as cc
        d = sweep[(sweep["run"] == CREEP_RUN) & sweep["model"].isin(list(models))]
        flange = cc.flange_shift(d, side="left")
        poses = {"centred": 0.0, **({"flange": flange} if flange is not None else {})}
        reg = pieces.shared["registry"]
        names = [m for m in models if reg.create(m).tags().creep_forces] + \
            (["halfspace"] if record["models"][-1:] == ["halfspace"] else [])
        record["creep_poses_m"] = poses
        record["creep_models"] = names
        if not names:
            return None
        # the reference first: it is most of the creep curves' time
        order = sorted(((m, label, shift) for m in names for label, shift in poses.items()),
                       key=lambda p: p[0] != "halfspace")
        futures = {(m, label): pieces.submit(_creep_piece, m, label, shift) for m, label, shift in order}
        return [futures[(m, label)] for m in names for label in poses]
    except Exception as exc:  # noqa: BLE001
        record["creep_error"] = f"{type(exc).__name__}: {exc}"
        record["creep_traceback"] = traceback.format_exc(limit=10)
        return None


def _write_creep(store: ResultStore, creep, record: dict) -> None:
    """Creep curves at the centred and the flange pose into ``creep.parquet`` / ``creep.csv``; errors go to
    ``record["creep_error"]`` (the sweep is still worth showing)."""
    import pandas as pd
    try:
        cr = pd.concat([f.result() for f in creep], ignore_index=True)
        cr.insert(0, "run", CREEP_RUN)
        atomic_write_parquet(store.sweeps_dir / "creep.parquet", cr)
        atomic_write_bytes(store.sweeps_dir / "creep.csv", cr.to_csv(index=False).encode())
        record["tables"].append({"run": CREEP_RUN, "file": "creep.parquet", "kind": "creep", "rows": len(cr)})
    except Exception as exc:  # noqa: BLE001
        record["creep_error"] = f"{type(exc).__name__}: {exc}"
        record["creep_traceback"] = traceback.format_exc(limit=10)


# -- the pieces, in this process or in forked ones ---------------------------------------------------------
_SIDES = ("left", "right")
#: what the pieces read (set by _Pieces before the processes fork: they inherit it, nothing is pickled)
_SHARED: dict[str, Any] = {}


def _models_piece(run: str):
    """compare_models' table of the selected models on one run."""
    from contact_models import sweep as sweep_mod
    sh = _SHARED
    return sweep_mod.compare_models(models=list(sh["models"]), setups={run: sh["setups"][run]},
                                    registry=sh["registry"])


def _reference_piece(run: str, side: str):
    """compare_models' rows of the ``halfspace`` reference on one run and wheel (static_sweep prepares a model
    per wheel, so a wheel alone is computed as in the whole sweep)."""
    from contact_models import sweep as sweep_mod
    sh = _SHARED
    model = sh["registry"].create("halfspace")
    df = sweep_mod.static_sweep(model, sh["setups"][run], sh["shifts"], SWEEP_LOAD, sides=(side,))
    df.insert(0, "run", run)
    df.insert(0, "model", model.name)
    return df


def _creep_piece(model: str, label: str, shift: float):
    """compare_creep's rows of one model at one pose (it characterises each model and pose on its own)."""
    from contact_models import creep_curves as cc
    sh = _SHARED
    return cc.compare_creep([model], sh["setups"][CREEP_RUN], {label: shift}, SWEEP_LOAD, side="left",
                            registry=sh["registry"])


class _Done:
    """A piece computed in this process: ``result()`` returns its value or raises its error (a Future's API)."""

    def __init__(self, fn, args):
        try:
            self.value, self.error = fn(*args), None
        except Exception as exc:  # noqa: BLE001 - raised again by result(), where the serial code would raise it
            self.value, self.error = None, exc

    def result(self):
        if self.error is not None:
            raise self.error
        return self.value


def _pool_init(parent_pid: int) -> None:
    from .procs import die_with_parent, reset_worker_signals
    reset_worker_signals()
    die_with_parent(parent_pid)


class _Pieces:
    """Runs the pieces in this process (``jobs`` 1, or without ``fork``) or in a pool of forked processes
    (a process pool that fails its pieces, rather than waiting forever, when a worker dies)."""

    def __init__(self, jobs: int, **shared):
        import multiprocessing as mp
        import os

        _SHARED.clear()
        _SHARED.update(shared)
        self.shared = _SHARED
        self.pool = None
        if jobs > 1 and "fork" in mp.get_all_start_methods():
            from concurrent.futures import ProcessPoolExecutor
            self.pool = ProcessPoolExecutor(jobs, mp_context=mp.get_context("fork"), initializer=_pool_init,
                                            initargs=(os.getpid(),))

    def submit(self, fn, *args):
        if self.pool is None:
            return _Done(fn, args)
        from .procs import stop_signals_blocked
        with stop_signals_blocked():       # workers may be started here
            return self.pool.submit(fn, *args)

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
        _SHARED.clear()


def sweep_key(models, registry, reference_shifts) -> str:
    """What the sweeps depend on: models + parameters, the Run 1/2 scenarios, the shifts, the code version."""
    from scenarios import load_scenario, scenario_hash
    names = [m for m in models if m != "halfspace"] + (["halfspace"] if "halfspace" in registry else [])
    scen = {}
    for run in SWEEP_RUNS:
        try:
            scen[run] = scenario_hash(load_scenario(run))
        except Exception:  # noqa: BLE001 - the sweep records its own failure
            scen[run] = None
    text = json.dumps(json_safe({"models": {m: registry.get(m).param_defaults() for m in names if m in registry},
                                 "scenarios": scen, "shifts": list(reference_shifts or []), "creep": CREEP_RUN,
                                 "code": package_versions().get("wrbench_git")}), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def previous_sweeps(store: ResultStore) -> dict | None:
    """The stored sweeps manifest, or None when there is none or it cannot be read (then they are recomputed)."""
    try:
        return store.sweeps_manifest()
    except StoreError:
        return None


def _sweeps_main(root, models, reference_shifts, key, parent_pid):
    from contact_models import default_registry

    from .procs import die_with_parent, reset_worker_signals
    reset_worker_signals()
    die_with_parent(parent_pid)
    run_sweeps(ResultStore(root), models, registry=default_registry(), reference_shifts=reference_shifts,
               log=lambda m: print(m, file=sys.stderr), key=key, jobs=os.cpu_count() or 1)


class SweepJob:
    """The static sweeps in their own process (started after the matrix, so case timings stay clean)."""

    def __init__(self, store: ResultStore, models, reference_shifts=REFERENCE_SWEEP_SHIFTS, key: str | None = None):
        import os

        from .procs import mp_context, stop_signals_blocked
        self.store = store
        # not a daemon: daemonic processes may not start the pool of _Pieces. It still ends with the main
        # process (die_with_parent), and run_matrix joins it or terminates it (Ctrl-C).
        self.proc = mp_context().Process(target=_sweeps_main, name="wrbench sweeps", daemon=False,
                                         args=(str(store.root), list(models), reference_shifts, key, os.getpid()))
        with stop_signals_blocked():
            self.proc.start()

    def join(self, log) -> str | None:
        if self.proc.is_alive():
            log("waiting for the static contact sweeps ...")
        self.proc.join()
        m = previous_sweeps(self.store)
        if m is None:
            err = f"the sweeps process exited with code {self.proc.exitcode} without a result"
            self.store.write_sweeps_manifest({"status": "failed", "error": err, "tables": []})
            return err
        return m.get("error")

    def terminate(self) -> None:
        if self.proc.is_alive():
            self.proc.terminate()
        self.proc.join(timeout=5)
