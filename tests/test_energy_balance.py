"""The cycle energy balance of periodic states, and no periodic state looked for where none exists.

First law of the gas over one period (docs/model.md, sections 3 and 8): the work done on the gas by
the volume change equals the heat it lost through its walls, :math:`W_{pV} + Q_{in} = 0`. A state
that misses it is not a periodic state; a group of chambers whose valve dissipates without a heat
path has none at all (the dissipated work stays in the gas every cycle).
"""

import json

import numpy as np
import pytest

import airspring as asp
from airspring.analysis import harmonic as H
from airspring.analysis.energy import BALANCE_TOL, NoPeriodicState, cycle_balance, no_periodic_state, unheated_groups
from airspring.analysis.sweep import sweep
from airspring.numerics.solve import Stats
from airspring.physics.geometry import AreaTable, Chamber
from airspring.physics.valves import LinearValve, PressureLimitingValve
from helpers_models import reference

EXAMPLE = "examples/lfd_2chamber.toml"


def _no_heat(model):
    return model.replace(heat_transfer_coefficient=0.0)


def _no_walls(model):
    return model.replace(
        chambers=[Chamber(c.name, c.volume, c.displacement_area, c.bearing_area, 0.0) for c in model.chambers]
    )


# -- the balance -----------------------------------------------------------------------------------


def test_cycle_balance_of_given_quadratures():
    # work 2 J on the gas, 2 J lost: closed; 1 J lost: half of the work stays in the gas, 1 J of the
    # largest term, W_d = 2.5 J (0.5 J of it dissipated by the elements)
    ok = cycle_balance(2.0, -2.0, 2.0, 0.5)
    assert ok.ok and ok.residual == 0.0 and ok.gain == 0.0 and ok.work == 2.5 and ok.heat_lost == 2.0
    bad = cycle_balance(2.0, -1.0, 2.0, 0.5)
    assert not bad.ok and bad.residual == pytest.approx(0.4, rel=1e-15) and bad.gain == 1.0
    assert "not a periodic state" in bad.text()
    # just inside and just outside the tolerance, relative to the largest term (2.5 J of W_d)
    assert cycle_balance(2.0, -2.0 + 0.99 * BALANCE_TOL * 2.5, 2.0, 0.5).ok
    assert not cycle_balance(2.0, -2.0 + 1.01 * BALANCE_TOL * 2.5, 2.0, 0.5).ok
    # a gain the state's periodicity residual accounts for is no violation
    assert cycle_balance(2.0, -1.0, 2.0, 0.5, unresolved=1.0).ok


@pytest.mark.parametrize("a, f", [(1e-4, 0.1), (1e-3, 2.0), (1e-2, 10.0), (3e-3, 100.0)])
def test_periodic_states_close_their_balance(a, f):
    # the reference LFD: gas and quadratures agree with the first law to the shooting's resolution
    # (measured 8e-7 at 3 mm, 2 Hz; 2.6e-4 at 0.1 mm, 0.1 Hz where W_d is 1.4e-4 J against 6.7 kJ of
    # internal energy); 3e-4 bounds the measured values
    r = asp.characterize(asp.load_config(EXAMPLE), a, f)
    assert r.converged and r.valid and r.balance.ok
    assert r.balance_residual < 3e-4
    assert r.balance.work_on_gas == pytest.approx(r.wd_gas, rel=1e-6)  # A_T = A: W_pV = W_gas
    s = r.summary()
    assert s["energy_balance_residual"] == r.balance_residual and s["heat_lost_j"] > 0


def test_a_state_that_violates_the_balance_is_not_converged():
    # the state the shooting finds without a heat path (energy held, residual 2e-9): fed to the builder
    # of the characteristics directly (characterize itself refuses to look for it)
    model = _no_heat(asp.load_config(EXAMPLE))
    exc = H.Harmonic(3e-3, 2.0, 0.0)
    t_out = np.arange(200) * exc.period / 200
    stats = Stats()
    run = H._periodic(model, exc, t_out, stats)
    assert run.converged and run.residual < 1e-7  # the period map alone calls it periodic
    r = H._result(model, exc, "periodic", run, t_out, stats, H.MAX_TEMPERATURE)
    assert not r.converged and not r.ok and not r.balance.ok
    # the whole dissipation stays in the gas: gain = W_d (5.9 J) to the quadratures' precision
    assert r.balance.gain == pytest.approx(r.wd, rel=1e-6) and r.wd > 5.0
    assert r.balance.heat_lost == 0.0 and r.balance_residual == pytest.approx(1.0, rel=1e-6)
    assert "cycle energy balance" in r.warning() and "not a periodic state" in r.warning()


def test_rig_protocol_reports_the_gain_of_its_last_cycle():
    # cycles from rest without a heat path: the gas gains W_d every cycle (first law), the gain measured
    # from the states (energies at the cycle's ends) against W_d from the samples: to 1e-3 (sampled loop)
    r = asp.characterize(_no_heat(asp.load_config(EXAMPLE)), 3e-3, 2.0, protocol="cycles", cycles=4)
    assert r.balance.gain == pytest.approx(r.wd, rel=1e-3)
    assert r.converged  # the rig protocol's own criterion (c_dyn settled); the balance informs
    assert "energy_balance_residual" in r.summary()


# -- no heat path ---------------------------------------------------------------------------------


def test_groups_without_heat_path():
    m = asp.load_config(EXAMPLE)
    assert unheated_groups(m) == [] and no_periodic_state(m) == ""
    assert unheated_groups(_no_heat(m)) == [["upper", "lower"]]
    assert unheated_groups(_no_walls(m)) == [["upper", "lower"]]
    # one wall of the group is a heat path for the group
    c = list(m.chambers)
    one = m.replace(chambers=[c[0], Chamber(c[1].name, c[1].volume, c[1].displacement_area, c[1].bearing_area, 0.0)])
    assert unheated_groups(one) == []
    why = no_periodic_state(_no_heat(m))
    assert "no periodic state exists" in why and "--cycles" in why and "heat path" in why


def test_groups_without_dissipation_or_without_open_valve_are_not_refused():
    area = AreaTable.constant
    a = Chamber("a", 1e-3, area(0.01), area(0.01), 0.0)
    b = Chamber("b", 1e-3, area(-0.005), area(-0.005), 0.05)
    c = Chamber("c", 1e-3, area(0.004), area(0.004), 0.0)
    kw = dict(initial_pressure=5e5, ambient_pressure=1e5, heat_transfer_coefficient=0.0)
    # a closed adiabatic chamber: reversible, it has a periodic state; a valve between a and b: no
    assert unheated_groups(asp.LFD([a], [], **kw)) == []
    assert unheated_groups(asp.LFD([a, b], [LinearValve(("a", "b"), conductance=1e-8)], **kw)) == [["a", "b"]]
    # with a heat path on b (h > 0) the group is heated; the closed chamber c has no valve
    heated = dict(kw, heat_transfer_coefficient=20.0)
    assert unheated_groups(asp.LFD([a, b, c], [LinearValve(("a", "b"), conductance=1e-8)], **heated)) == []
    # c joined to a (no wall on either): that group dissipates without a heat path, b alone does not
    assert unheated_groups(asp.LFD([a, b, c], [LinearValve(("a", "c"), conductance=1e-8)], **heated)) == [["a", "c"]]
    # a pressure-limiting valve without leak is closed at rest: it may never open (the balance decides)
    plv = PressureLimitingValve(("a", "b"), opening_pressure=1e5, area_resilience=1e-11, max_area=1e-6)
    assert unheated_groups(asp.LFD([a, b], [plv], **kw)) == []


def test_closed_adiabatic_chamber_has_a_periodic_state_that_closes_its_balance():
    # isentropic compression: no heat, no dissipation, W_pV = 0 over the cycle
    area = AreaTable.constant
    m = asp.LFD(
        [Chamber("a", 1e-3, area(0.01), area(0.01), 0.0)],
        [],
        initial_pressure=5e5,
        ambient_pressure=1e5,
        heat_transfer_coefficient=0.0,
    )
    r = asp.characterize(m, 1e-3, 2.0)
    assert r.converged and r.valid and r.balance.ok
    # |W_pV| and W_d are round-off of their quadratures (4 zhat |p A| 1e-6 = 0.1 J bounds them; measured 1e-11)
    assert abs(r.balance.work_on_gas) < 1e-6 and abs(r.wd) < 1e-6


def test_characterize_refuses_before_any_shooting(monkeypatch):
    def never(*a, **k):
        raise AssertionError("shooting attempted")

    monkeypatch.setattr(H, "periodic_steady_state", never)
    for m in (_no_heat(asp.load_config(EXAMPLE)), _no_walls(asp.load_config(EXAMPLE))):
        with pytest.raises(NoPeriodicState, match="no periodic state exists.*upper, lower.*--cycles"):
            asp.characterize(m, 3e-3, 2.0)
    # the rig protocol and the fixed-energy cycle remain
    assert asp.characterize(_no_heat(reference()), 1e-3, 2.0, protocol="cycles", cycles=3).wd > 0
    with pytest.raises(ValueError, match="fixed_energy.*without heat exchange"):
        asp.characterize(reference(), 1e-3, 2.0, protocol="fixed_energy")


def test_sweep_rows_say_no_periodic_state_without_shooting(monkeypatch):
    import airspring.analysis.sweep as S

    def never(*a, **k):
        raise AssertionError("a point was computed")

    monkeypatch.setattr(S, "characterize", never)
    s = sweep(_no_heat(asp.load_config(EXAMPLE)), [1e-3, 2e-3], [1.0, 2.0, 5.0], workers=1, progress=False)
    t = s.table
    assert len(t) == 6 and not t["converged"].any() and not t["valid"].any()
    assert t["error"].str.contains("NoPeriodicState: no periodic state exists").all()
    assert list(t["frequency_hz"]) == [1.0, 2.0, 5.0] * 2 and s.counts()["failed"] == 6


def test_sweep_table_carries_the_balance():
    s = sweep(asp.load_config(EXAMPLE), [1e-3], [1.0, 2.0], workers=1, progress=False)
    t = s.table
    assert s.ok and (t["energy_balance_residual"] < 3e-4).all() and (t["heat_lost_j"] > 0).all()


def test_vehicle_response_balance_and_no_heat_path():
    from dataclasses import replace

    from airspring.vehicle import load_quarter_car, response

    car = load_quarter_car("examples/quarter_car.toml")
    r = response(car, [1e-3], [1.5], workers=1, progress=False).table
    # measured 5.8e-8 at 1 mm, 1.5 Hz (6e-7 at 12 Hz): the response shoots to 3e-7 of the state scales
    assert bool(r["converged"].iloc[0]) and r["energy_balance_residual"].iloc[0] < 1e-3
    cold = replace(car, lfd=_no_heat(car.lfd))
    r = response(cold, [1e-3], [1.5, 3.0], workers=1, progress=False).table
    assert not r["converged"].any() and r["error"].str.contains("no periodic state exists").all()
    assert r["error"].str.contains("vehicle ride").all() and not r["error"].str.contains("--cycles").any()


# -- the command line -----------------------------------------------------------------------------


def _no_heat_config(tmp_path, reference_config_path):
    text = reference_config_path.read_text(encoding="utf-8").replace(
        'coefficient = "20 W/(m^2*K)"', 'coefficient = "0 W/(m^2*K)"'
    )
    assert '"0 W/(m^2*K)"' in text
    p = tmp_path / "no_heat.toml"
    p.write_text(text, encoding="utf-8")
    return p


def test_cli_harmonic_without_heat_path_exits_3(cli, tmp_path, reference_config_path):
    cfg = _no_heat_config(tmp_path, reference_config_path)
    r = cli("harmonic", cfg, "-a", 3, "-f", 2, "--out", tmp_path / "out")
    assert r.exit_code == 3
    assert "no periodic state exists" in r.stderr and "--cycles" in r.stderr and "Traceback" not in r.stderr
    assert "converged: yes" not in r.stdout
    r = cli("sweep", cfg, "-a", 1, "--frequency", 1, "--frequency", 2, "--workers", 1)
    assert r.exit_code == 3 and "0 of 2 points converged" in r.stdout and "no periodic state exists" in r.stderr
    r = cli("harmonic", cfg, "-a", 3, "-f", 2, "--cycles", 4)  # the rig protocol is what is left
    assert r.exit_code == 0 and "gained" in r.stdout


def test_cli_harmonic_prints_and_writes_the_balance(cli, tmp_path, reference_config_path):
    r = cli("harmonic", reference_config_path, "-a", 3, "-f", 2, "--out", tmp_path / "out")
    assert r.exit_code == 0 and "cycle energy balance: work done on the gas" in r.stdout
    s = json.loads((tmp_path / "out" / "summary.json").read_text(encoding="utf-8"))
    assert s["energy_balance_residual"] < 3e-4 and s["heat_lost_j"] == pytest.approx(s["wd_j"], rel=1e-5)
