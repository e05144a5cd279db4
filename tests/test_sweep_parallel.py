"""``sweep`` gives the same table in this process, on a local pool (threads by default) and on a dask cluster.

How the work is split (``airspring.analysis.sweep``): one *chain* per (parameter set,
amplitude) -- its frequencies in ascending order, each point warm-starting the shooting
from its neighbour -- cut into ``ceil(2 workers / (sets x amplitudes))`` chunks for a
single parameter set. Whenever the chunks are the same, every point goes through the same
sequence of floating-point operations wherever it runs, so the results are bit-identical
(asserted to 1e-12; measured 0). With one amplitude the chunking does change with the
number of workers (1 chain with workers=1, 4 with workers=2), so some points start from a
different guess and converge to a different point inside the shooting tolerance
(``shooting_tol`` = 1e-7 of the state scale): measured 1.5e-6 in c_dyn and 2.4e-6 in W_d
at 2 mm, asserted within 1e-5 (the slow thermal mode has a multiplier close to 1, which amplifies
the state residual into the characteristics by up to ~1/(1 - mu)).
"""

from __future__ import annotations

from concurrent.futures import Executor, Future

import numpy as np
import pytest

from airspring.analysis.sweep import sweep
from airspring.model import SolverOptions
from helpers_models import reference

distributed = pytest.importorskip("distributed")

#: deliberately unsorted: the table must come back in this order
FREQS = [3.0, 0.05, 20.0, 0.5, 100.0, 1.0, 0.2, 8.0]
AMPS4 = [1e-3, 3e-3, 1.5e-3, 2e-3]  # 4 amplitudes: the same chains for 1 and 2 workers
VALUES = ("cdyn_n_per_mm", "wd_j", "loss_angle_deg")


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1", dashboard_address=None)
    c = Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()


@pytest.fixture(scope="module")
def model():
    return reference()


def _check_order(table, sets, amps, freqs):
    expect = [(s, a * 1e3, f) for s in range(sets) for a in amps for f in freqs]
    got = list(zip(table["set"], table["amplitude_mm"], table["frequency_hz"]))
    assert got == expect


def _assert_same(t1, t2, rel):
    for col in VALUES:
        np.testing.assert_allclose(t2[col].to_numpy(), t1[col].to_numpy(), rtol=rel, atol=0.0, err_msg=col)
    assert list(t2["converged"]) == list(t1["converged"])


def test_identical_chains_give_identical_results(model, client):
    serial = sweep(model, AMPS4, FREQS, workers=1, progress=False).table
    pool = sweep(model, AMPS4, FREQS, workers=2, progress=False).table
    dask = sweep(model, AMPS4, FREQS, executor=client.get_executor(), workers=2, progress=False).table
    for t in (serial, pool, dask):
        _check_order(t, 1, AMPS4, FREQS)
        assert t["converged"].all() and t["error"].isna().all()
    _assert_same(serial, pool, 1e-12)
    _assert_same(serial, dask, 1e-12)


def test_different_chunking_agrees_within_the_shooting_tolerance(model, client):
    amps = [2e-3]
    serial = sweep(model, amps, FREQS, workers=1, progress=False).table
    pool = sweep(model, amps, FREQS, workers=2, progress=False).table
    dask = sweep(model, amps, FREQS, executor=client.get_executor(), workers=2, progress=False).table
    for t in (serial, pool, dask):
        _check_order(t, 1, amps, FREQS)
        assert t["converged"].all()
    _assert_same(serial, pool, 1e-5)
    _assert_same(pool, dask, 1e-12)  # same worker count -> same chunks -> same arithmetic


def test_parameter_study_keeps_the_good_set_when_one_cannot_be_integrated(model, client):
    # set 1 cannot be integrated: 5 steps are not enough for one period (IntegrationError per point)
    bad = model.replace(solver=SolverOptions(max_steps=5))
    amps = [1e-3]
    tables = [
        sweep(None, amps, FREQS, models=[model, bad], workers=1, progress=False).table,
        sweep(None, amps, FREQS, models=[model, bad], workers=2, progress=False).table,
        sweep(None, amps, FREQS, models=[model, bad], executor=client.get_executor(), progress=False).table,
    ]
    for t in tables:
        _check_order(t, 2, amps, FREQS)
        good, failed = t[t["set"] == 0], t[t["set"] == 1]
        assert good["converged"].all() and good["error"].isna().all()
        assert not failed["converged"].any()
        assert failed["error"].str.contains("too many steps").all()
        assert failed["cdyn_n_per_mm"].isna().all()
    _assert_same(tables[0][tables[0]["set"] == 0], tables[1][tables[1]["set"] == 0], 1e-12)
    _assert_same(tables[0][tables[0]["set"] == 0], tables[2][tables[2]["set"] == 0], 1e-12)


class _LosesOneTask(Executor):
    """Wraps an executor; the task of (set, amplitude) ``lost`` fails as if its worker had died."""

    def __init__(self, inner, lost):
        self.inner, self.lost = inner, lost

    def submit(self, fn, /, *args, **kwargs):
        if (args[1], args[2]) == self.lost:
            fut = Future()
            fut.set_exception(OSError("worker lost (simulated)"))
            return fut
        return self.inner.submit(fn, *args, **kwargs)

    def shutdown(self, wait=True, **kw):
        pass


def test_a_lost_task_is_reported_with_its_parameters(model, client):
    amps = [1e-3, 2e-3]
    ex = _LosesOneTask(client.get_executor(), lost=(0, 2e-3))
    t = sweep(model, amps, FREQS, executor=ex, progress=False).table
    _check_order(t, 1, amps, FREQS)
    lost, kept = t[t["amplitude_mm"] == 2.0], t[t["amplitude_mm"] == 1.0]
    assert kept["converged"].all() and kept["error"].isna().all()
    assert not lost["converged"].any()
    assert lost["error"].str.contains("OSError: worker lost").all()
    assert sorted(lost["frequency_hz"]) == sorted(FREQS)


def test_figure6_sweep_of_the_bundled_example_converges_everywhere(reference_config_path):
    # required: "converges on every point of a 0.01-100 Hz sweep of each bundled configuration,
    # including self-heating" (h = 20 W/(m^2 K), up to ~3 K warmer at 3 mm and 10 Hz)
    from airspring.io.config import load_config

    model = load_config(reference_config_path)
    r = sweep(model, [1e-3, 2e-3, 3e-3], np.logspace(-2, 2, 41), workers=2, progress=False)
    t = r.table
    assert len(t) == 123 and t["converged"].all() and t["error"].isna().all()
    assert (t["residual"] <= model.solver.shooting_tol).all()
    assert (t.filter(like="t_mean_").max(axis=1) > 293.15 + 1.0).any()  # self-heating is in it


def test_valve_area_sweep_figure_6b(reference_config_path, tmp_path):
    # Figure 6b: the W_d maximum moves with the valve area (f0 ∝ A_b, eq. (22)) and keeps its height (eq. (20))
    from airspring.analysis.sweep import valve_area_sweep
    from airspring.io.config import load_config

    model = load_config(reference_config_path)
    freqs = np.logspace(-1, 1.5, 11)
    r = valve_area_sweep(model, [2e-6, 4e-6, 8e-6], 2e-3, freqs, workers=1, progress=False)
    t = r.table
    assert list(t["valve_area_mm2"].unique()) == [2.0, 4.0, 8.0] and t["converged"].all()
    peak = t.loc[t.groupby("valve_area_mm2")["wd_j"].idxmax()]
    assert list(peak["frequency_hz"]) == sorted(peak["frequency_hz"])  # larger valve: higher f0
    assert np.ptp(peak["wd_j"]) / peak["wd_j"].mean() < 0.1  # the coarse grid's peaks
    r.plot(tmp_path / "fig6b.png")
    assert (tmp_path / "fig6b.png").stat().st_size > 10_000
