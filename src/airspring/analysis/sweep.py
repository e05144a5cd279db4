r"""Sweeps of harmonic characteristics over amplitude x frequency (x parameter sets), Figure 6.

Work is split into chains: the frequencies of one (model, amplitude) in ascending order, so
every point warm-starts its shooting from the periodic state of its neighbour. Chains run on
all local cores by default (a thread pool: the compiled kernels release the GIL; or a process
pool, ``executor="processes"``), or on any :class:`concurrent.futures.Executor` (a
``dask.distributed`` cluster through ``Client.get_executor()``). Results come back in input
order; a point that fails is reported with its parameters and an ``error`` text and does not
lose the others. Every row says whether its point converged and whether it is physically
valid (``valid``, with the reason in ``validity``; :func:`~airspring.analysis.thermal.check_validity`).
"""

from __future__ import annotations

import contextlib
import os
import threading
from concurrent.futures import Executor, ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..io.arguments import optional_workers, positive_numbers, real_number, require_model, whole_number
from ..numerics.shooting import jacobian_threads, set_jacobian_threads
from .energy import NoPeriodicState, no_periodic_state
from .harmonic import MIN_SAMPLES, _check_protocol, characterize, temperature_bound
from .progress import ProgressBar
from .thermal import MAX_TEMPERATURE

if TYPE_CHECKING:
    import pandas as pd

    from ..model import LFD

__all__ = [
    "COLUMNS",
    "LOCAL_EXECUTORS",
    "SweepResult",
    "sweep",
    "valve_area_sweep",
    "with_valve_area",
    "DEFAULT_EXECUTOR",
    "default_workers",
    "local_executor",
    "run_tasks",
    "warm_chain",
    "end_with_parent",
    "Stopped",
]

#: the local executors by name (``executor=`` of :func:`sweep` and the other sweeps): a thread pool (the
#: compiled kernels release the GIL, nothing to start) or a pool of worker processes
LOCAL_EXECUTORS = ("threads", "processes")
#: the local pool when none is named: processes, which measured faster than threads on a two-core machine
#: (Figure-6 sweep 1.59x against 1.42x one core, benchmarks/README.md); threads are there to be chosen
DEFAULT_EXECUTOR = "processes"

#: the columns every sweep table starts with
COLUMNS = (
    "set",
    "amplitude_mm",
    "frequency_hz",
    "cdyn_n_per_mm",
    "wd_j",
    "loss_angle_deg",
    "converged",
    "valid",
    "validity",
)


def _run_chain(
    model, set_index, amplitude, frequencies, protocol, cycles, samples, offset, max_temperature=MAX_TEMPERATURE
):
    """Worker: one warm-started chain of frequencies (:func:`warm_chain` over :func:`characterize`).

    Each point starts from a secant prediction in log frequency through the periodic states
    of the two previous points (the previous one alone for the second point); the rig
    protocol warm-starts nothing.
    """

    def solve(f, x_guess):
        r = characterize(
            model,
            amplitude,
            f,
            offset=offset,
            protocol=protocol,
            cycles=cycles,
            samples=samples,
            x_guess=x_guess,
            max_temperature=max_temperature,
        )
        return r.summary(), (r.state if protocol != "cycles" and r.converged else None)

    def base(f):
        return {"set": set_index, "amplitude_mm": amplitude * 1e3, "frequency_hz": f}

    return warm_chain(solve, frequencies, 2 * model.n_chambers, base)


def _predict(done, logf, n_positive):
    """Secant extrapolation in log frequency of the last two periodic states (None without any).

    Falls back to the last state if the extrapolated masses or energies (the first
    ``n_positive`` entries) would not stay positive.
    """
    if not done:
        return None
    if len(done) == 1:
        return done[-1][1]
    (l1, x1), (l2, x2) = done[-2], done[-1]
    x = x2 + (x2 - x1) * (logf - l2) / (l2 - l1)
    return x if np.all(x[:n_positive] > 0) else x2


def _chunks(freqs, parts):
    parts = max(1, min(parts, len(freqs)))
    return [c for c in np.array_split(np.asarray(freqs, float), parts) if len(c)]


@dataclass
class SweepResult:
    """A sweep table (one row per point) with the plot of Figure 6.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per point (:func:`sweep`'s Returns).
    group : str
        The column whose values get one curve each in :meth:`plot`: the amplitude (Figure 6a) or,
        for :func:`valve_area_sweep`, the valve area (Figure 6b).

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> s = asp.sweep(model, [1e-3], [1.0, 10.0], workers=1, progress=False)
    >>> s.ok, s.group, len(s.table)
    (True, 'amplitude_mm', 2)
    >>> s.table["wd_j"].round(3).tolist()                   # [J]
    [0.141, 0.394]
    """

    table: pd.DataFrame
    group: str = "amplitude_mm"

    def to_pandas(self):
        return self.table

    @property
    def all_converged(self) -> bool:
        return bool(self.table["converged"].all())

    @property
    def all_valid(self) -> bool:
        return bool(self.table["valid"].all())

    @property
    def ok(self) -> bool:
        """Every point converged and is physically valid."""
        return self.all_converged and self.all_valid

    def counts(self) -> dict:
        """Number of points: ``points``, ``converged``, ``valid``, ``failed`` (raised an error) and ``ok`` (both)."""
        t = self.table
        failed = t["error"].notna() if "error" in t else t["converged"] & False
        return {
            "points": len(t),
            "converged": int(t["converged"].sum()),
            "valid": int(t["valid"].sum()),
            "failed": int(failed.sum()),
            "ok": int((t["converged"] & t["valid"]).sum()),
        }

    def plot(self, path=None, by=None, **kw):
        """Figure 6: c_dyn and W_d over log frequency, one curve per value of ``by`` (default :attr:`group`).

        Points that did not converge or are not valid are drawn as open circles.
        """
        from ..plotting import plot_sweep

        by = by or self.group
        if by == "valve_area_mm2" and "label_fmt" not in kw:
            kw["label_fmt"] = lambda v: f"A_b = {v:g} mm^2"
        table = self.table
        if "valid" in table and not table["valid"].all():  # an invalid point is drawn like an unconverged one
            table = table.assign(converged=table["converged"] & table["valid"])
            kw["title"] = ((kw.get("title") or "") + " (open circles: not converged or not valid)").strip()
        return plot_sweep(table, path=path, by=by, **kw)


def with_valve_area(model, area: float):
    """``model`` with the area of every valve sized by an area set to ``area`` [m^2] (a schedule removed).

    Each valve's kind says whether it has an open area (``sized_by_area``) and sets it (``with_area``).
    """
    valves = [v.with_area(float(area)) if v.sized_by_area else v for v in model.valves]
    if not any(v.sized_by_area for v in model.valves):
        raise ValueError("a valve-area sweep needs at least one valve sized by its area (an orifice)")
    return model.replace(valves=tuple(valves))


def valve_area_sweep(
    model: LFD, areas: Sequence[float], amplitude: float, frequencies: Sequence[float], **kw: Any
) -> SweepResult:
    """Figure 6b: the sweep over frequency for several valve areas [m^2] at one amplitude [m].

    Keywords as :func:`sweep`. The table gets a column ``valve_area_mm2``; :meth:`SweepResult.plot`
    draws one curve per area.

    Parameters
    ----------
    model : LFD
        The air spring air damping system.
    areas : sequence of float
        Valve areas [m^2]: every valve of ``model`` is given each area in turn.
    amplitude : float
        Compression amplitude [m].
    frequencies : sequence of float
        [Hz].
    **kw
        As :func:`sweep`.

    Returns
    -------
    SweepResult
        One row per valve area and frequency (:func:`sweep`'s columns, with ``valve_area_mm2``).

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> s = asp.valve_area_sweep(model, [2e-6, 8e-6], 1e-3, [3.0], workers=1, progress=False)
    >>> print(s.table[["valve_area_mm2", "cdyn_n_per_mm", "wd_j", "converged"]].round(3).to_string(index=False))
     valve_area_mm2  cdyn_n_per_mm  wd_j  converged
                2.0        399.628 0.571       True
                8.0        116.446 0.287       True
    """
    require_model(model)
    areas = positive_numbers(areas, "areas", "m^2")
    amplitude = real_number(amplitude, "amplitude", "m", minimum=0.0)
    res = sweep(model, [amplitude], frequencies, models=[with_valve_area(model, a) for a in areas], **kw)
    table = res.table
    table.insert(len(COLUMNS), "valve_area_mm2", [areas[int(k)] * 1e6 for k in table["set"]])
    return SweepResult(table, group="valve_area_mm2")


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def sweep(
    model: LFD,
    amplitudes: Sequence[float],
    frequencies: Sequence[float],
    *,
    protocol: str = "periodic",
    cycles: int | None = None,
    samples: int = 200,
    offset: float = 0.0,
    executor: Executor | str | None = None,
    workers: int | None = None,
    progress: bool = True,
    models: Sequence | None = None,
    max_temperature: float = MAX_TEMPERATURE,
) -> SweepResult:
    """Characterize every (parameter set, amplitude, frequency).

    Parameters
    ----------
    model : LFD
        The model (ignored when ``models`` is given).
    amplitudes : sequence of float
        [m].
    frequencies : sequence of float
        [Hz].
    protocol, cycles, samples, offset, max_temperature :
        As :func:`~airspring.analysis.harmonic.characterize` (``cycles`` only with ``protocol="cycles"``).
    executor : {"threads", "processes"} or concurrent.futures.Executor, optional
        Where to run the chains: a local pool of ``workers`` processes (the default, None:
        :data:`DEFAULT_EXECUTOR`) or threads (:data:`LOCAL_EXECUTORS`; ``workers=1`` runs in this
        process), or any executor (a dask cluster's). The results do not depend on it (the chains
        are the same for the same ``workers``).
    workers : int, optional
        Workers of the local pool (default: the cores this process may use).
    progress : bool
        Show a progress bar on stderr (default True).
    models : sequence of LFD, optional
        A parameter study: one model per parameter set (column ``set`` indexes them).

    Returns
    -------
    SweepResult
        Table sorted by set, amplitude, frequency in the order given; ``converged``, ``valid``
        and ``validity`` per point (:meth:`SweepResult.counts`), the cycle energy balance
        (``energy_balance_residual``, ``energy_gain_j``, ``work_on_gas_j``, ``heat_lost_j``:
        :class:`~airspring.analysis.energy.CycleBalance`). A parameter set without a periodic
        state (:func:`~airspring.analysis.energy.no_periodic_state`) is not shot: its rows carry
        the reason in ``error``.

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> s = asp.sweep(model, [1e-3], [0.1, 1.0, 10.0], workers=1, progress=False)
    >>> print(s.table[["frequency_hz", "cdyn_n_per_mm", "converged", "valid"]].round(1).to_string(index=False))
     frequency_hz  cdyn_n_per_mm  converged  valid
              0.1           26.9       True   True
              1.0           60.8       True   True
             10.0          436.9       True   True
    """
    models = (
        [require_model(m, f"models[{k}]") for k, m in enumerate(models)]
        if models is not None
        else [require_model(model)]
    )
    freqs = positive_numbers(frequencies, "frequencies", "Hz")
    amps = positive_numbers(amplitudes, "amplitudes", "m")
    offset = real_number(offset, "offset", "m")
    workers = optional_workers(workers)
    executor = local_executor(executor)
    whole_number(samples, "samples", MIN_SAMPLES)
    max_temperature = temperature_bound(max_temperature)
    _check_protocol(protocol, cycles)  # a bad protocol or number of cycles fails here, not at every point
    order = np.argsort(freqs, kind="stable")
    sorted_f = [freqs[k] for k in order]
    workers = workers or default_workers()
    n_chains_per = max(1, -(-workers * 2 // max(1, len(amps) * len(models))))  # keep every worker busy
    tasks, none = [], []
    for s, m in enumerate(models):
        why = no_periodic_state(m) if protocol == "periodic" else ""
        for a in amps:
            m.check_stroke(offset - a, offset + a)
            if why:  # no periodic state to look for: every point says so, none is shot
                none += _failed_chain((m, s, a, sorted_f), NoPeriodicState(why))
                continue
            for chunk in _chunks(sorted_f, n_chains_per if len(models) == 1 else 1):
                tasks.append((m, s, a, list(chunk), protocol, cycles, samples, offset, max_temperature))
    bar = ProgressBar(progress, sum(len(t[3]) for t in tasks), "sweep")
    try:
        results = _execute(tasks, executor, workers, bar) if tasks else []
    finally:
        bar.close()
    return SweepResult(_table([r for chain in results for r in chain] + none, amps, freqs))


def _failed_chain(task, exc):
    """The rows of a chain whose worker died or was lost, with the reason."""
    m, s, a, fl = task[:4]
    return [
        {
            "set": s,
            "amplitude_mm": a * 1e3,
            "frequency_hz": f,
            "converged": False,
            "valid": False,
            "validity": "the point failed (see error)",
            "error": f"{type(exc).__name__}: {exc}",
        }
        for f in fl
    ]


def _execute(tasks, executor, workers, bar):
    """Rows of every chain of ``tasks``, in task order: in this process, on a local pool or on ``executor``."""
    return _run_all(
        _run_chain,
        tasks,
        lambda t: len(t[3]),
        _failed_chain,
        executor,
        workers,
        bar,
        warm=lambda: _warm_compiled_code(tasks[0][0]),
    )


def local_executor(executor):
    """``executor=`` of the sweeps: None, a name of :data:`LOCAL_EXECUTORS` or a ``concurrent.futures.Executor``; else
    a ValueError naming it."""
    if executor is None or isinstance(executor, Executor) or executor in LOCAL_EXECUTORS:
        return executor
    raise ValueError(
        f"executor = {executor!r}: expected {' or '.join(map(repr, LOCAL_EXECUTORS))}, or a "
        "concurrent.futures.Executor (a dask cluster's: Client.get_executor())"
    )


class Stopped(Exception):
    """A chain on a local thread pool ended early: the sweep was interrupted (Ctrl-C)."""


#: set while the sweeps of this process are being interrupted: chains on local threads end at their next point
_STOP = threading.Event()


def _run_all(fn, tasks, size, failed, executor, workers, bar, warm=None):
    """``fn(*task)`` for every task (each returns a list of rows) -> the lists, in task order.

    In this process for ``workers == 1`` and a local executor (one core: one Jacobian thread), else
    on a local pool of ``workers`` threads (``executor`` None or ``"threads"``; one Jacobian thread
    each) or processes (``"processes"``; ``warm()`` first loads the compiled code here, so that
    forked workers inherit it), or on the given ``executor``. ``size(task)`` is the task's number of
    points (for ``bar``); a task whose worker dies becomes ``failed(task, exc)``.
    """
    executor = local_executor(executor)
    results = [None] * len(tasks)
    local = executor is None or isinstance(executor, str)
    if local and workers == 1:
        with jacobian_threads(1):  # one worker means one core
            for k, t in enumerate(tasks):
                results[k] = fn(*t)
                bar.advance(size(t))
        return results
    threads = (executor or DEFAULT_EXECUTOR) == "threads"
    if local and not threads and warm is not None:
        warm()
    if threads:
        ex = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="airspring-sweep")
    elif local:
        ex = ProcessPoolExecutor(max_workers=workers, initializer=end_with_parent, initargs=(os.getpid(),))
    else:
        ex = executor
    with jacobian_threads(1) if threads else contextlib.nullcontext():  # the cores are taken by the chains
        return _collect(ex, fn, tasks, size, failed, bar, results, own=local, threads=threads)


def _collect(ex, fn, tasks, size, failed, bar, results, own, threads):
    """Submit every task to ``ex`` and gather the rows in task order (an interrupt ends an own pool at once)."""
    from concurrent.futures import as_completed

    try:
        futs = {ex.submit(fn, *t): k for k, t in enumerate(tasks)}
        for fut in as_completed(futs):
            k = futs[fut]
            try:
                results[k] = fut.result()
            except Exception as exc:  # a worker died or the cluster lost it: keep the other points
                results[k] = failed(tasks[k], exc)
            bar.advance(size(tasks[k]))
    except BaseException:  # KeyboardInterrupt (SIGINT), SystemExit: the local workers end now
        if threads:
            _STOP.set()  # the running chains end at their next point; the pending ones are cancelled
            ex.shutdown(wait=True, cancel_futures=True)
            _STOP.clear()
        elif own:
            _stop_pool(ex)
        raise
    if own:
        ex.shutdown()
    return results


#: Linux ``prctl`` option: the signal a process gets when its parent ends
_PR_SET_PDEATHSIG = 1


def end_with_parent(parent: int) -> None:
    """Initializer of a local worker process: it ends when the process ``parent`` (its pid) ends.

    On Linux the kernel sends it SIGTERM when its parent ends, however the parent ends (SIGTERM,
    SIGHUP, SIGKILL, a crash); elsewhere a daemon thread checks every 0.5 s that the parent is
    still its parent.
    """
    import signal

    try:
        import ctypes

        ok = ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM)) == 0
    except (OSError, AttributeError):
        ok = False
    if os.getppid() != parent:  # the parent ended before the death signal was set up
        os._exit(1)
    if not ok:
        import threading
        import time

        def watch():
            while os.getppid() == parent:
                time.sleep(0.5)
            os._exit(1)

        threading.Thread(target=watch, daemon=True, name="end-with-parent").start()


def _stop_pool(ex: ProcessPoolExecutor) -> None:
    """End a local pool at once: pending chains cancelled, the running workers terminated."""
    processes = list((getattr(ex, "_processes", None) or {}).values())  # the pool's worker processes
    ex.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.terminate()


def run_tasks(fn, tasks, size, failed, *, executor=None, workers=1, progress=True, warm=None, label="sweep"):
    """The sweep executors for any chains (e.g. :func:`airspring.vehicle.response`): :func:`_run_all` with a progress
    bar.

    ``fn(*task)`` returns the rows of one task (a module-level function, so that it pickles);
    ``size(task)`` its number of points; ``failed(task, exc)`` the rows of a task whose worker died.
    """
    bar = ProgressBar(progress, sum(size(t) for t in tasks), label)
    try:
        return _run_all(fn, tasks, size, failed, executor, workers, bar, warm)
    finally:
        bar.close()


#: what a failing point raises (reported in its row, never lost with the others)
POINT_ERRORS = (ValueError, RuntimeError, ArithmeticError, np.linalg.LinAlgError)


#: intermediate frequencies tried, in turn, between the last converged point of a chain and a point that
#: failed from its prediction: natural continuation in smaller steps (a resonance that sharpens with the
#: amplitude -- the quarter car's wheel hop at 1 mm -- moves the periodic state too far for one step)
SUBSTEPS = (3, 9)
#: a converged point further from the chain's prediction than this many times the predicted change has
#: jumped (:func:`_jumped`); below :data:`JUMP_FLOOR` (relative) no jump is seen
JUMP, JUMP_FLOOR = 1.0, 0.05
#: thermal diagnoses (:data:`~airspring.analysis.thermal.CASES`) under which no smaller step can find a state
NO_STATE = ("runaway", "implausible")


def warm_chain(solve, frequencies, n_positive, base):
    """One warm-started chain of frequencies (in the order given) for any periodic analysis; never raises for a
    failing point.

    ``solve(f, x_guess)`` returns ``(row, state)``: the row of the table and the periodic state
    to warm-start the next point (``None`` when the point did not converge). Each point starts
    from a secant prediction in log frequency (:func:`_predict`, the first ``n_positive`` entries
    must stay positive). A point that fails from there is approached again from the last converged
    one in smaller steps (:data:`SUBSTEPS`), and a point still failing after the chain (the first
    one of a chain, from rest) from the converged point after it, backward; its row's ``substeps``
    says how many were needed. A point that converged but left the branch the chain follows
    (:func:`_jumped`: a multi-valued response, e.g. a resonance that bends over) is approached in
    smaller steps too, so that a sweep follows its branch up to the fold as a slow sweep on a rig
    would. No point is approached again whose thermal diagnosis (a rig row's
    ``thermal_case``) found that no plausible state exists, nor one whose shooting converged but whose
    Jenkins histories did not repeat (:func:`_retry`). ``base(f)`` gives the identifying
    columns of a row (also of a failing point, which gets ``converged = False``, ``valid = False``
    and an ``error``).
    """
    import multiprocessing

    if multiprocessing.current_process().name != "MainProcess":
        set_jacobian_threads(1)  # a worker process of a pool or cluster: the cores are taken by the others
    freqs = [float(f) for f in frequencies]
    rows, states = [], []
    done = []  # (log f, periodic state) of the converged points of the chain, latest last
    for f in freqs:
        if _STOP.is_set():
            raise Stopped("the sweep was interrupted")
        guess = _predict(done, np.log(f), n_positive)
        row, state = _point(solve, f, base, guess)
        if state is None and done and _retry(row):
            row, state = _approach(solve, done, f, n_positive, base, row)
        elif state is not None and _jumped(done, guess, state, n_positive):
            row, state = _follow(solve, done, f, n_positive, base, row, state)
        done = (done + [(np.log(f), state)])[-2:] if state is not None else []
        rows.append(row)
        states.append(state)
    for k in range(len(freqs) - 2, -1, -1):
        if states[k] is None and states[k + 1] is not None and _retry(rows[k]):
            rows[k], states[k] = _approach(
                solve, [(np.log(freqs[k + 1]), states[k + 1])], freqs[k], n_positive, base, rows[k]
            )
    return rows


def _jumped(done, guess, state, n_positive) -> bool:
    """Whether a converged point left the branch the chain follows: its masses and energies (the first
    ``n_positive`` entries) are further from the secant prediction than :data:`JUMP` times the
    predicted change from the last point (and than :data:`JUMP_FLOOR` of themselves)."""
    if len(done) < 2:
        return False
    prev = done[-1][1][:n_positive]
    x, g = state[:n_positive], guess[:n_positive]
    miss = np.max(np.abs(x - g) / np.abs(x))
    step = np.max(np.abs(g - prev) / np.abs(prev))
    return bool(miss > max(JUMP * step, JUMP_FLOOR))


def _follow(solve, done, f, n_positive, base, row, state):
    """A point that jumped (:func:`_jumped`), approached again in smaller steps -> (row, state).

    Where the branch goes on to ``f`` the smaller steps stay on it and their state is taken (its
    ``substeps`` the number of intermediate points); where it ends before ``f`` (a fold) they leave
    it too and arrive where the direct step did. Where they fail, the direct result is kept.
    """
    new, other = _approach(solve, done, f, n_positive, base, row)
    return (new, other) if other is not None else (row, state)


def _retry(row) -> bool:
    """Whether a failed point may be approached again: it was computed, no diagnosis ruled a state out, and
    not only the Jenkins histories failed to repeat (a vehicle row's ``jenkins_repeat``: smaller steps in
    frequency do not change that)."""
    return row["error"] is None and row.get("thermal_case") not in NO_STATE and row.get("jenkins_repeat", True)


def _point(solve, f, base, guess):
    """``solve`` one point -> (row with ``base(f)``, ``substeps`` 0 and ``error``, state); an error is kept in the
    row."""
    try:
        row, state = solve(f, guess)
    except POINT_ERRORS as exc:
        return {
            **base(f),
            "converged": False,
            "valid": False,
            "validity": "the point failed (see error)",
            "substeps": 0,
            "error": f"{type(exc).__name__}: {exc}",
        }, None
    return {**row, **base(f), "substeps": 0, "error": None}, state


def _approach(solve, done, f, n_positive, base, row):
    """Approach ``f`` from the last converged point of ``done`` in :data:`SUBSTEPS` smaller steps -> (row, state).

    The first row that converged (its ``substeps`` the number of intermediate frequencies), else
    the given failed ``row`` and None. The intermediate points are not kept.
    """
    lf = np.log(f)
    for n_sub in SUBSTEPS:
        chain = list(done)
        for lg in np.linspace(chain[-1][0], lf, n_sub + 2)[1:-1]:
            _, state = _point(solve, float(np.exp(lg)), base, _predict(chain, lg, n_positive))
            if state is None:
                break
            chain = (chain + [(lg, state)])[-2:]
        else:
            new, state = _point(solve, f, base, _predict(chain, lf, n_positive))
            if state is not None:
                return {**new, "substeps": n_sub}, state
    return row, None


def _table(rows, amps, freqs):
    """The sweep table: :data:`COLUMNS` first, rows by set, amplitude and frequency in the order given."""
    import pandas as pd

    df = pd.DataFrame(rows)
    for col in COLUMNS:
        if col not in df:
            df[col] = np.nan
    df["_f"] = df["frequency_hz"].map({f: k for k, f in enumerate(freqs)})
    df["_a"] = df["amplitude_mm"].map({a * 1e3: k for k, a in enumerate(amps)})
    df = df.sort_values(["set", "_a", "_f"]).drop(columns=["_f", "_a"]).reset_index(drop=True)
    df["converged"] = df["converged"].fillna(False).astype(bool)
    df["valid"] = df["valid"].fillna(False).astype(bool)
    df["validity"] = df["validity"].fillna("").astype(str)
    rest = [c for c in df.columns if c not in COLUMNS]
    return df[list(COLUMNS) + rest]


def _warm_compiled_code(model):
    """Load the compiled kernels in this process before forking workers (they inherit them).

    The compiled code is loaded on the first call, whatever its outcome: a model the warm-up point
    fails for (e.g. a small ``solver.max_steps``) is reported by the sweep's own points.
    """
    try:
        characterize(model, 1e-4, 1.0, samples=16)
    except RuntimeError:
        pass
