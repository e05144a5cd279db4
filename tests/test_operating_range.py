"""The periodic state over the whole operating range, and the right diagnosis where it has none.

Where the bundled example has a periodic state of plausible temperature, ``characterize`` finds it;
where it has none (the dissipation outgrows the wall heat transfer: thermal runaway) the result is
flagged not converged / not valid and the thermal balance says which case it is, with its numbers.
"""

from __future__ import annotations

import numpy as np
import pytest

import airspring as asp
import airspring.analysis.continuation as continuation
from airspring.analysis.harmonic import characterize
from airspring.analysis.sweep import valve_area_sweep, with_valve_area
from airspring.analysis.thermal import MAX_TEMPERATURE, thermal_balance, wd_roundoff


@pytest.fixture(scope="module")
def example():
    from pathlib import Path

    return asp.load_config(Path(__file__).resolve().parents[1] / "examples" / "lfd_2chamber.toml")


def _flagged(r, case):
    """Not converged, not valid, with the thermal case named in the warning."""
    assert not r.converged and not r.valid and not r.ok
    assert r.thermal is not None and r.thermal.case == case
    assert r.validity and r.thermal.text() in r.warning()


# -- the cases as users met them -----------------------------------------------------------------


def test_40mm_2hz_is_a_thermal_runaway(example):
    # as a user met it: not converged (residual 0.07), 94.6 / 97.7 K printed as a result. The periodic map has
    # no fixed point at any plausible temperature: 4 cycles from rest already rise by ~28 K per cycle
    # and the valve dissipates 5x what the walls remove.
    r = characterize(example, 40e-3, 2.0)
    _flagged(r, "runaway")
    assert "below the ambient" in r.validity  # 96 K mean: impossible in a periodic state
    b = r.thermal
    assert b.rise_per_cycle > 10.0 and b.dissipated_power > 3 * b.heat_removal
    assert np.isnan(b.equilibrium_temperature)


def test_40mm_2hz_rig_protocol_shows_the_runaway(example):
    # as a user met it: "--cycles 20 shows 1343 K after 20 cycles and rising": the rig protocol integrates it
    # honestly; the result is flagged (mean temperature far above 150 degC) and still rising.
    r = characterize(example, 40e-3, 2.0, protocol="cycles", cycles=20)
    assert not r.valid and "above the bound" in r.validity
    assert r.mean_temperature.min() > 1000.0
    assert r.thermal is not None and r.thermal.case == "runaway"


@pytest.mark.parametrize("amplitude_mm, frequency", [(74.0, 50.0), (70.0, 10.0), (60.0, 5.0)])
def test_large_strokes_without_a_periodic_state(example, amplitude_mm, frequency):
    # as a user met it: mean temperatures 2.3 K, 14.6 K, 28 K printed as results
    r = characterize(example, amplitude_mm * 1e-3, frequency)
    _flagged(r, "runaway")
    assert r.thermal.rise_per_cycle > 20.0


def test_large_orifice_at_1khz(example):
    # as a user met it: orifice 1000 mm^2 at 1000 Hz, "not converged, 83 K" (3 mm)
    r = characterize(with_valve_area(example, 1000e-6), 3e-3, 1000.0)
    _flagged(r, "runaway")


def test_implausible_equilibrium_is_estimated_and_flagged(example):
    # 20 mm at 2 Hz has a periodic state, at 525 K: above the default bound of 150 degC, so not valid,
    # and the thermal balance of 4 cycles from rest predicts that temperature (estimate 532 K; the
    # power law of W_d in T is an approximation: 3 %)
    r = characterize(example, 20e-3, 2.0)
    assert r.converged and not r.valid and "above the bound 423.1 K" in r.validity
    assert r.thermal.case == "implausible"
    assert r.thermal.equilibrium_temperature == pytest.approx(r.mean_temperature.mean(), rel=0.03)
    # with a bound the user accepts, the same state is valid
    assert characterize(example, 20e-3, 2.0, max_temperature=600.0).ok


@pytest.mark.parametrize("amplitude, frequency", [(10e-3, 10.0), (30e-3, 0.5), (50e-3, 0.2)])
def test_thermal_balance_predicts_the_periodic_temperature(example, amplitude, frequency):
    # "converging": the equilibrium of W_d(T) f = H (T - T_a) estimated from 4 cycles from rest lies
    # within 3 % of the mean temperature of the periodic state (the power law in T is approximate)
    b = thermal_balance(example, amplitude, frequency)
    r = characterize(example, amplitude, frequency)
    assert b.case == "converging" and r.ok and r.thermal is None
    tw = r.mean_temperature.mean()  # equal wall areas: the wall-weighted mean
    assert b.equilibrium_temperature == pytest.approx(tw, rel=0.03)


def test_sweep_at_40mm_marks_and_counts(example):
    # as a user met it: "sweep -a 40 --fmin 0.01 --fmax 100 --points 9: 4 of 9 converged" (the W_d = -0.0104 J of an
    # unconverged iterate there came from the old finite-difference Newton; the variational one ends elsewhere)
    s = asp.sweep(example, [40e-3], np.logspace(-2, 2, 9), workers=1, progress=False)
    t = s.table
    assert s.counts() == {"points": 9, "converged": 4, "valid": 4, "failed": 0, "ok": 4}
    assert not s.ok
    assert (t["converged"] == t["valid"]).all()  # every unconverged point is a runaway too
    assert (t.loc[~t["valid"], "validity"].str.len() > 0).all()
    assert (t.loc[~t["converged"], "thermal_case"] == "runaway").all()
    # the W_d < 0 rule itself: tests/test_validity.py; here no number of an unconverged point is valid
    assert not t.loc[~t["converged"], "valid"].any() and (t["residual"][~t["converged"]] > 1e-3).all()


# -- energy balance of the periodic state --------------------------------------------------------


@pytest.mark.parametrize("amplitude, frequency", [(1e-3, 2.0), (10e-3, 10.0), (30e-3, 0.5)])
def test_periodic_energy_balance(example, amplitude, frequency):
    # over a period the gas returns to its energy: what the gas dissipates leaves through the walls,
    # W_d,gas f = h sum A_W (T_mean - T_a) (the balance the thermal diagnosis is built on). Exact up
    # to the shooting residual (1e-7 of the energy scale per period) and the 200-sample mean of T.
    r = characterize(example, amplitude, frequency)
    aw = np.array([c.wall_area for c in example.chambers])
    removed = example.heat_transfer_coefficient * aw @ (r.mean_temperature - example.ambient_temperature)
    assert r.wd_gas * frequency == pytest.approx(removed, rel=1e-4)


# -- continuation where Newton fails ---------------------------------------------------------------


def _crippled(model, newton):
    """The model with a shooting that cannot reach the periodic state from rest (few Newton steps, no warm-up)."""
    return model.replace(solver=asp.SolverOptions(max_newton=newton, warmup_cycles=0))


def test_warm_up_rescues_a_slow_thermal_mode(example):
    # 10 mm at 10 Hz: the thermal time constant is ~90 cycles; with 2 Newton steps from rest the
    # shooting fails, a warm-up of 2 time constants brings it close enough. Same state as the default
    # solver within the shooting tolerance amplified by the slow mode (measured 1e-7).
    ref = characterize(example, 10e-3, 10.0)
    r = characterize(_crippled(example, 2), 10e-3, 10.0)
    assert r.ok and r.continuation.startswith("shooting after a warm-up of")
    assert r.cdyn == pytest.approx(ref.cdyn, rel=1e-5) and r.wd == pytest.approx(ref.wd, rel=1e-5)


def test_homotopy_in_amplitude(example, monkeypatch):
    # continuation from a converged neighbour: the state at 3.75 mm (found from rest) followed up
    # to 30 mm, every step warm-started from the previous one (the warm-up is switched off here;
    # 3 Newton steps: 4 reach the state from rest, 2 are too few for the homotopy's steps as well)
    monkeypatch.setattr(continuation, "STRATEGIES", (continuation._homotopy,))
    ref = characterize(example, 30e-3, 0.5)
    plain = characterize(_crippled(example, 3), 30e-3, 0.5)
    assert plain.ok and plain.continuation.startswith("continuation in amplitude from 3.75 mm")
    assert plain.cdyn == pytest.approx(ref.cdyn, rel=1e-5) and plain.wd == pytest.approx(ref.wd, rel=1e-5)


def test_homotopy_where_shooting_from_rest_stalls(example, monkeypatch):
    # found by a scan of 1800 points (h 20 .. 2e5, 0.01 .. 1000 mm^2, 1 .. 67.5 mm, 1e-4 .. 1e3 Hz):
    # 41 points, all large strokes through a nearly closed valve with a fast wall (h f ~ 6e3 .. 6e7),
    # where Newton from rest stalls after one step with the default solver; the amplitude homotopy
    # finds them all. One of them, checked three ways: it satisfies the periodic energy balance,
    # lies between the secant bounds, and is the same state from another start of the homotopy.
    model = with_valve_area(example.replace(heat_transfer_coefficient=2e3), 0.01e-6)
    a, f = 67.5e-3, 10**0.5
    monkeypatch.setattr(continuation, "STRATEGIES", ())
    assert not characterize(model, a, f).converged  # today's failure, reproduced
    monkeypatch.setattr(continuation, "STRATEGIES", (continuation._warmup, continuation._homotopy))
    r = characterize(model, a, f)
    assert r.ok and r.continuation.startswith("continuation in amplitude")
    aw = np.array([c.wall_area for c in model.chambers])
    removed = model.heat_transfer_coefficient * aw @ (r.mean_temperature - model.ambient_temperature)
    assert r.wd_gas * f == pytest.approx(removed, rel=1e-4)
    lo, hi = secant_bounds(model, r)
    assert lo < r.cdyn < hi
    monkeypatch.setattr(continuation, "START_FRACTION", 1 / 4)
    other = characterize(model, a, f)
    assert other.ok and other.continuation != r.continuation
    # the same fixed point within the shooting tolerance (1e-7 of the state scale), amplified by the
    # slow mass mode of the nearly closed valve: measured 2.7e-6 in c_dyn, 1.7e-6 in W_d
    assert other.cdyn == pytest.approx(r.cdyn, rel=1e-5) and other.wd == pytest.approx(r.wd, rel=1e-5)


def test_no_rescue_without_a_plausible_state(example, monkeypatch):
    # a thermal runaway is not "rescued" into a number: no continuation is attempted
    called = []
    monkeypatch.setattr(continuation, "STRATEGIES", (lambda *a: called.append(a) or (None, "x"),))
    r = characterize(example, 40e-3, 2.0)
    assert not r.ok and not called and r.continuation == ""


# -- the operating range -------------------------------------------------------------------------

#: wall heat transfer of the range test [W/(m^2 K)]. The hardest corner, 67.5 mm at 1 kHz through a
#: 1000 mm^2 orifice, dissipates ~2.8 kJ per cycle, 2.8 MW; to keep its mean gas temperature below
#: 150 degC the walls (2 x 800 cm^2) must remove that at T - T_a < 130 K: h > 2.8e6 / (0.16 * 130)
#: = 1.3e5. With h = 2e5 every point of the grid has a plausible periodic state (380 K there, the
#: others < 345 K); with the example's 20 W/(m^2 K) the large strokes at 1 kHz run away (above).
H_RANGE = 2e5
AREAS_MM2 = (0.01, 4.0, 1000.0)
FREQUENCIES = (1e-4, 0.1, 1.0, 30.0, 300.0, 1e3)


def _vanishing_stroke(model):
    """Smallest |z| at which a chamber volume reaches zero (constant areas: V_i / |A_i| on its side)."""
    return min(c.volume / abs(c.displacement_area(0.0)) for c in model.chambers)


def secant_bounds(model, r):
    r"""Lower and upper bound of the gas c_dyn of a harmonic result ``r`` [N/m] at its mean gas state.

    The swing of the gas force :math:`F = \sum_i (p_i - p_a) A_{T,i}` over the stroke is largest when
    no mass moves between the chambers and no heat crosses the walls: each chamber is then a
    reversible adiabatic spring, :math:`p_i = p_i^* (V_i(z_0)/V_i(z))^\kappa`, the stiffest a gas
    volume can be (flow or heat exchange only relax its pressure towards that of its neighbour or
    towards isothermal). Taking :math:`p_i^* = \bar p_i`, the chamber's mean pressure over the
    cycle, errs on the safe side: on an adiabat :math:`p` is convex in :math:`z`, so its cycle mean
    lies above its value at :math:`z_0`. Secant: :math:`c_{ad} = [F(z_0+\hat z) - F(z_0-\hat z)]/(2\hat z)`.

    The swing is smallest when the valve equalizes the pressures and the walls hold the temperature:
    one isothermal volume :math:`V = \sum V_i`, :math:`p = M R T_{lo}/V(z)`, with the total mass M and
    the lowest of the chamber mean temperatures and the ambient (a lower temperature, a softer gas).
    """
    z0, a, ch = r.offset, r.amplitude, model.chambers
    pbar = r.pressure.mean(axis=0)
    kappa, pa = model.gas.kappa, model.ambient_pressure

    def f_adiabatic(z):
        return sum(
            (pb * (c.volume_at(z0) / c.volume_at(z)) ** kappa - pa) * c.bearing_area(z) for c, pb in zip(ch, pbar)
        )

    mass_rt = (
        model.initial_masses().sum() * model.gas.gas_constant * min(r.mean_temperature.min(), model.ambient_temperature)
    )

    def f_isothermal(z):
        return (mass_rt / sum(c.volume_at(z) for c in ch) - pa) * sum(c.bearing_area(z) for c in ch)

    return (
        (f_isothermal(z0 + a) - f_isothermal(z0 - a)) / (2 * a),
        (f_adiabatic(z0 + a) - f_adiabatic(z0 - a)) / (2 * a),
    )


def test_periodic_state_over_the_operating_range(example):
    # corners and edges of the range: amplitudes 0.1 mm .. 90 % of the stroke at which the upper
    # chamber would vanish (75 mm), 1e-4 .. 1e3 Hz, orifice areas 0.01 .. 1000 mm^2; 54 points
    # from rest (about 4 s; at 300 Hz the largest stroke through 0.01 and 4 mm^2 needs the
    # continuation in amplitude). Every point: converged, valid, W_d >= 0 beyond round-off, c_dyn between
    # the isothermal open-valve and the adiabatic closed-valve secant stiffness. Tolerance 1e-5 on the
    # bounds: at 1e-4 Hz through 1000 mm^2 c_dyn *is* the isothermal bound (measured -4e-7: the
    # refined 200-sample extrema and the shooting tolerance).
    base = example.replace(heat_transfer_coefficient=H_RANGE)
    stroke = 0.9 * _vanishing_stroke(base)
    assert stroke == pytest.approx(67.5e-3)
    amplitudes = (0.1e-3, 10e-3, stroke)
    failures = []
    for area in AREAS_MM2:
        model = with_valve_area(base, area * 1e-6)
        for a in amplitudes:
            for f in FREQUENCIES:
                r = characterize(model, a, f)
                lo, hi = secant_bounds(model, r)
                tol = wd_roundoff(a, max(abs(r.force).max(), 1.0))
                good = (
                    r.converged
                    and r.valid
                    and r.wd >= -tol
                    and r.wd_gas >= -tol
                    and lo * (1 - 1e-5) <= r.cdyn <= hi * (1 + 1e-5)
                    and r.mean_temperature.max() < MAX_TEMPERATURE
                )
                if not good:
                    failures.append((area, a * 1e3, f, r.converged, r.validity, r.cdyn, lo, hi, r.wd))
    assert not failures, failures


def test_sweep_chain_over_the_range(example):
    # the same range through a sweep (warm-started chains in frequency, the path of `airspring sweep`):
    # the largest stroke through the largest and the smallest orifice, 8 frequencies 1e-4 .. 1e3 Hz
    base = example.replace(heat_transfer_coefficient=H_RANGE)
    stroke = 0.9 * _vanishing_stroke(base)
    s = valve_area_sweep(base, [0.01e-6, 1000e-6], stroke, np.logspace(-4, 3, 8), workers=1, progress=False)
    assert s.ok, s.table[["valve_area_mm2", "frequency_hz", "converged", "validity"]]
    assert (s.table["wd_j"] > -1e-6).all()
