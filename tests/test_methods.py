"""The engine's two Rosenbrock methods (Rodas4, Rodas5P): their orders, their agreement, and the choice between them.

Numbers measured when this file was written (2-core box, docs/engine.md, "Two methods"):

* Fixed steps of T/ns over 5/8 of a period of a 30 mm stroke of one chamber with wall heat
  transfer and a Maxwell branch (no valve, so no kink: a smooth problem), against rtol 1e-13.
  State errors fall by 2^4.85 ... 2^5.00 per halving with Rodas4 (the leading error term is
  small on this problem) and 2^5.09 ... 2^5.34 with Rodas5P, which is 16 to 30 times more
  accurate at the same step. The force at mid-step (the dense output) falls by 2^3.72 ... 2^4.00
  with Rodas4 (its interpolant is of order 3) and 2^4.95 ... 2^5.14 with Rodas5P (order 4).
  A wrong coefficient leaves a method of order 1 to 3.
* The reference quarter car's 15 s ride on a class B road (synthetic), rtol 1e-9: the two
  methods' comfort and road-holding numbers agree to 2e-9, the time series to 3e-7 of its rms.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from airspring.excitation import Harmonic
from airspring.io.config import ConfigError, load_config
from airspring.model import LFD, METHOD_NAMES, SolverOptions
from airspring.numerics.kernels import layout, pack
from airspring.numerics.solve import DEFAULT_METHOD, advance, rest_state, state_scales
from airspring.numerics.tableaus import METHODS, RODAS4, RODAS5P, STAGES, generate_stages
from airspring.physics.elements import Maxwell
from airspring.physics.geometry import AreaTable, Chamber
from airspring.vehicle import RIDE_METHOD, load_quarter_car, ride, ride_solver
from airspring.vehicle.road import iso8608
from helpers_models import reference


def smooth_chamber() -> LFD:
    """One chamber (no valve, so no kink of a valve law), wall heat transfer and a Maxwell branch."""
    c = AreaTable.constant
    return LFD(
        chambers=[Chamber("only", 1.5e-3, c(0.02), c(0.02), 0.08)],
        valves=[],
        elements=[Maxwell(stiffness=(2e4,), relaxation_time=(0.01,))],
        initial_pressure=9e5,
        ambient_pressure=1e5,
        initial_temperature=293.15,
        ambient_temperature=293.15,
        heat_transfer_coefficient=20.0,
    )


def fixed_step_errors(method):
    """State and mid-step force errors of fixed steps T/ns, ns = 8 ... 64, against rtol 1e-13."""
    model = smooth_chamber()
    f = 3.0
    T, t1 = 1 / f, 0.625 / f  # 5/8 of a period: not where errors of a whole period cancel
    exc = Harmonic(0.03, f)  # 30 mm on 75 mm of gas column: strongly nonlinear
    P = pack(model, exc)
    sc = state_scales(model, P)
    y0 = rest_state(model, P)
    nd = layout(P.n, P.nq)["n_dynamic"]
    hist = np.zeros(P.nj + 1)
    es, eo = [], []
    for ns in (8, 16, 32, 64):
        h = T / ns  # the excitation's turning points T/4 and 3T/4 are step ends
        t_out = (np.arange(ns * 5 // 8) + 0.5) * h
        y_ref, o_ref, _ = advance(
            P, hist, y0, 0.0, t1, 1e-13, 1e-15 * sc, T / 1000, T / 4, exc.stops(0.0, t1), t_out=t_out, method=method
        )
        # rtol 0.5 and an infinite atol: every step is accepted at hmax = h
        y, o, _ = advance(
            P, hist, y0, 0.0, t1, 0.5, 1e30 * sc, h, h, exc.stops(0.0, t1), t_out=t_out, method=method, switches=False
        )
        es.append(np.max(np.abs(y[:nd] - y_ref[:nd]) / sc[:nd]))
        eo.append(np.max(np.abs(o[:, 2] - o_ref[:, 2])) / np.ptp(o_ref[:, 2]))
    return np.array(es), np.array(eo)


@pytest.mark.parametrize("method, state_order, dense_order", [("rodas4", 4, 3), ("rodas5p", 5, 4)])
def test_fixed_step_convergence_order(method, state_order, dense_order):
    """The observed orders are those of the method (states) and of its interpolant + 1 (force at mid-step).

    Margins: 0.2 below the lowest measured order (4.85 / 3.72 with Rodas4, 5.09 / 4.95 with
    Rodas5P); a wrong coefficient gives an order of 1 to 3.
    """
    es, eo = fixed_step_errors(method)
    orders, dense = np.log2(es[:-1] / es[1:]), np.log2(eo[:-1] / eo[1:])
    assert np.all(orders > state_order - 0.2), (orders, es)
    assert np.all(dense > dense_order + 1 - 0.3), (dense, eo)


def test_rodas5p_is_more_accurate_at_the_same_step():
    """At 16 steps per period Rodas5P's states are 16-30x and its mid-step force 70x more accurate than Rodas4's."""
    e4, o4 = fixed_step_errors("rodas4")
    e5, o5 = fixed_step_errors("rodas5p")
    assert np.all(e5 < e4 / 10), (e4, e5)
    assert np.all(o5 < o4 / 20), (o4, o5)


def test_tableaus_are_consistent():
    r"""The transformed coefficients give back the method's own: :math:`\Gamma = (I/\gamma - C)^{-1}`,
    :math:`\alpha = a\Gamma`; the stage times are the row sums of :math:`\alpha` and the
    :math:`d_i` those of :math:`\Gamma` (Hairer & Wanner IV.7, eq. 7.25) -- what a transcription
    error breaks. The chained stages are at :math:`t + h` without a time term."""
    for tab, s in ((RODAS4, 6), (RODAS5P, 8)):
        assert tab.a.shape == tab.C.shape == (s, s) and tab.c.shape == tab.d.shape == (s,)
        gam = np.linalg.inv(np.eye(s) / tab.gamma - tab.C)
        alpha = tab.a @ gam
        np.testing.assert_allclose(alpha.sum(axis=1)[: tab.chain], tab.c[: tab.chain], rtol=0, atol=1e-12)
        np.testing.assert_allclose(gam.sum(axis=1), tab.d, rtol=0, atol=1e-12)
        assert np.all(tab.c[tab.chain - 1 :] == 1.0) and np.all(tab.d[tab.chain - 1 :] == 0.0)
    assert RODAS4.error_order == 4.0 and RODAS5P.error_order == 5.0


def test_the_generated_stage_code_is_current():
    """``numerics/_stages.py`` spells out the tableaus above; ``python -m airspring.numerics.tableaus`` rewrites it."""
    assert STAGES.read_text() == generate_stages()


def test_both_methods_agree_on_the_ride():
    """The reference quarter car on a class B road (synthetic) at rtol 1e-9: two methods, one answer."""
    car = load_quarter_car("examples/quarter_car.toml")
    speed = 60 / 3.6
    road = iso8608("B", 5.0 * speed, seed=3)
    runs = {}
    for method in ("rodas4", "rodas5p"):
        c = replace(car, lfd=car.lfd.replace(solver=SolverOptions(method=method)))
        runs[method] = ride(c, road, speed, rtol=1e-9)
    a, b = runs["rodas4"], runs["rodas5p"]
    sa, sb = a.summary(), b.summary()
    for key in ("body_accel_rms_m_s2", "body_accel_wk_rms_m_s2", "wheel_load_ratio_rms", "stroke_rms_mm"):
        assert sb[key] == pytest.approx(sa[key], rel=1e-7), key
    assert np.sqrt(np.mean((a.body_accel - b.body_accel) ** 2)) < 3e-6 * np.std(a.body_accel)
    assert b.steps < a.steps / 2  # Rodas5P takes fewer than half of Rodas4's steps on a road


def test_both_methods_agree_on_the_rig():
    """The reference LFD at 2 mm / 3 Hz, rtol 1e-10: the two methods' periodic states agree to 1e-8."""
    from airspring.analysis.harmonic import characterize

    tight = dict(rtol=1e-10, atol=1e-12, shooting_tol=1e-10)
    r4 = characterize(reference().replace(solver=SolverOptions(method="rodas4", **tight)), 2e-3, 3.0)
    r5 = characterize(reference().replace(solver=SolverOptions(method="rodas5p", **tight)), 2e-3, 3.0)
    assert r4.converged and r5.converged
    assert r5.cdyn == pytest.approx(r4.cdyn, rel=1e-8)
    assert r5.wd == pytest.approx(r4.wd, rel=1e-8)


def test_method_names_and_the_automatic_choice():
    assert set(METHOD_NAMES) == {"auto", *METHODS}
    assert SolverOptions().method == "auto" and DEFAULT_METHOD == "rodas4" and RIDE_METHOD == "rodas5p"
    assert ride_solver(SolverOptions()).method == "rodas5p"
    assert ride_solver(SolverOptions(method="rodas4")).method == "rodas4"  # an explicit choice is kept


def test_an_unknown_method_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match=r"method = 'rodas5'.*did you mean 'rodas5p'"):
        SolverOptions(method="rodas5")
    text = open("examples/lfd_2chamber.toml").read()
    cfg = tmp_path / "bad.toml"
    cfg.write_text(
        text + '\n[solver]\nmethod = "rodas"\n'
        if "[solver]" not in text
        else text.replace("[solver]", '[solver]\nmethod = "rodas"', 1)
    )
    with pytest.raises(ConfigError, match=r"solver.*expected one of auto, rodas4, rodas5p"):
        load_config(cfg)
    cfg.write_text(
        text + "\n[solver]\nmethod = 4\n"
        if "[solver]" not in text
        else text.replace("[solver]", "[solver]\nmethod = 4", 1)
    )
    with pytest.raises(ConfigError, match=r"solver.method.*expected a string"):
        load_config(cfg)
