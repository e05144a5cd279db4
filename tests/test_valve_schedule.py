"""The continuously variable valve (Figure 6b, eq. (22)): the area as a function of time."""

import numpy as np
import pytest

from airspring.analysis.history import simulate
from airspring.excitation import Harmonic
from airspring.physics.valves import OrificeValve
from helpers_models import R, reference


def _masses(model, r):
    v = np.array([[c.volume_at(z) for c in model.chambers] for z in r.z])
    return r.pressure * v / (R * r.temperature)


def test_constant_schedule_equals_fixed_area():
    exc = Harmonic(2e-3, 2.0)
    fixed = simulate(reference(area=4e-6), exc)
    sched = OrificeValve(
        between=("upper", "lower"), area=4e-6, schedule=(np.array([0.0, 10.0]), np.array([4e-6, 4e-6]))
    )
    table = simulate(reference(valve=sched), exc)
    assert np.max(np.abs(table.force - fixed.force)) < 1e-9 * np.max(np.abs(fixed.force))


def test_valve_opens_on_schedule():
    # closed until 0.5 s (every chamber keeps its mass exactly), then opened to 4 mm^2 within 1 ms
    sched = OrificeValve(
        between=("upper", "lower"),
        area=0.0,
        schedule=(np.array([0.0, 0.5, 0.501, 10.0]), np.array([0.0, 0.0, 4e-6, 4e-6])),
    )
    model = reference(valve=sched)
    r = simulate(model, Harmonic(2e-3, 2.0), t_out=np.linspace(0.0, 2.0, 801))
    m = _masses(model, r)
    closed = r.time < 0.5
    assert np.max(np.abs(m[closed] / m[0] - 1)) < 1e-7
    assert np.max(np.abs(m[~closed] / m[0] - 1)) > 1e-3  # mass moves once the valve is open
    # opened, the loop turns towards the one of the fixed 4 mm^2 valve: compare the last cycle's stiffness
    fixed = simulate(reference(area=4e-6), Harmonic(2e-3, 2.0), t_out=r.time)
    last = r.time >= 1.5
    c_sched = np.ptp(r.force[last]) / 4e-3
    c_fixed = np.ptp(fixed.force[last]) / 4e-3
    assert c_sched == pytest.approx(c_fixed, rel=0.02)
