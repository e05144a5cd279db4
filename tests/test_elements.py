"""Bellows elements in parallel with the gas (paper sections 4, 5; docs/model.md, section 6).

The element forces are reported apart from the gas force, so their closed forms are checked on a
full LFD: ``cdyn_elements`` and ``wd_elements`` of :class:`HarmonicResult`.
"""

import math

import numpy as np
import pytest

from airspring.analysis.coupled import mass_on_base
from airspring.analysis.harmonic import characterize
from airspring.excitation import Harmonic, Sampled
from airspring.numerics.kernels import pack
from airspring.numerics.solve import advance, rest_state, state_scales
from airspring.physics.elements import (
    Coulomb,
    Jenkins,
    Masing,
    Maxwell,
    Spring,
    jenkins_dissipation,
    jenkins_dynamic_stiffness,
    maxwell_loss_stiffness,
    maxwell_storage_stiffness,
)
from helpers_models import reference

K, FS = 2e5, 30.0  # Jenkins: 200 N/mm, 30 N -> slips beyond 0.15 mm


@pytest.mark.parametrize("amplitude", [0.3e-3, 1e-3, 3e-3])
def test_jenkins_closed_forms(amplitude):
    # W_d = 4 F_s (a - F_s/k), c_dyn = F_s/a (docs/model.md, section 6), to 0.1 %
    r = characterize(reference(elements=[Jenkins(K, FS)]), amplitude, 2.0)
    assert r.wd_elements == pytest.approx(float(jenkins_dissipation(amplitude, K, FS)), rel=1e-3)
    assert r.cdyn_elements == pytest.approx(float(jenkins_dynamic_stiffness(amplitude, K, FS)), rel=1e-3)
    # and the total dissipation is the sum of the parts
    assert r.wd == pytest.approx(r.wd_gas + r.wd_elements, rel=1e-12)


def test_jenkins_sticks_below_slip():
    r = characterize(reference(elements=[Jenkins(K, FS)]), 0.1e-3, 2.0)  # a < F_s/k = 0.15 mm
    assert abs(r.wd_elements) < 1e-9
    assert r.cdyn_elements == pytest.approx(K, rel=1e-6)


def test_coulomb_is_a_stiff_jenkins_element():
    a = 1e-3
    r = characterize(reference(elements=[Coulomb(FS)]), a, 1.0)
    k = FS / 1e-5
    assert r.wd_elements == pytest.approx(4 * FS * (a - FS / k), rel=1e-3)


def test_masing_is_the_sum_of_its_jenkins_elements():
    ks, fs = (2e5, 6e4, 1.5e4), (15.0, 25.0, 20.0)  # the synthetic bellows of tests/data/truth.toml
    a = 0.5e-3
    r = characterize(reference(elements=[Masing(ks, fs), Spring(8e3)]), a, 0.5)
    wd = sum(float(jenkins_dissipation(a, k, f)) for k, f in zip(ks, fs))
    assert r.wd_elements == pytest.approx(wd, rel=1e-3)
    # each Jenkins element peaks at +-min(F_s, k a) at the turning points, all in phase with z
    fmax = sum(min(f, k * a) for k, f in zip(ks, fs)) + 8e3 * a
    assert r.cdyn_elements == pytest.approx(fmax / a, rel=1e-3)


@pytest.mark.parametrize("frequency", [0.01, 0.1, 1.0, 10.0, 100.0])
def test_maxwell_storage_and_loss_stiffness(frequency):
    # K'(w), K''(w) of the Prony series over four decades, to 0.1 %, from the first harmonic of the element force
    c, tau, ce = np.array([6e3, 4e3, 3e3, 2e3]), np.array([0.002, 0.02, 0.2, 2.0]), 8e3
    a = 1e-3
    r = characterize(reference(elements=[Maxwell(tuple(c), tuple(tau), elastic_stiffness=ce)]), a, frequency)
    n = len(r.force_elements)
    f1 = 2.0 / n * np.sum(r.force_elements * np.exp(-2j * np.pi * np.arange(n) / n))
    z1 = 2.0 / n * np.sum(r.z * np.exp(-2j * np.pi * np.arange(n) / n))
    Kc = f1 / z1
    w = 2 * math.pi * frequency
    assert Kc.real == pytest.approx(float(maxwell_storage_stiffness(w, ce, c, tau)), rel=1e-3)
    assert Kc.imag == pytest.approx(float(maxwell_loss_stiffness(w, c, tau)), rel=1e-3)
    assert r.wd_elements == pytest.approx(math.pi * a * a * float(maxwell_loss_stiffness(w, c, tau)), rel=1e-3)


BELLOWS = [
    Spring(8e3),
    Masing((2e5, 6e4, 1.5e4), (15.0, 25.0, 20.0)),
    Maxwell((6e3, 4e3, 3e3, 2e3), (0.002, 0.02, 0.2, 2.0)),
]


def test_force_coupled_and_prescribed_formulations_agree():
    # A mass on the LFD over a moving base (force-coupled) gives a compression history z(t);
    # the same z(t) prescribed (sampled, 20 kHz) must give the same forces.
    model = reference(elements=BELLOWS)
    base = Harmonic(2e-3, 3.0)
    t = np.linspace(0, 1.0, 20001)
    fc = mass_on_base(model, base, 1.0, t_out=t)
    assert np.ptp(fc.z) > 1e-3  # the mass does move against the base: a real coupled response
    exc = Sampled(t, fc.z)
    P = pack(model, exc)
    y0 = rest_state(model, P)
    hist = np.zeros(P.nj + 1)
    _, out, _ = advance(
        P, hist, y0, 0.0, 1.0, 1e-9, 1e-12 * state_scales(model, P), 1e-4, 0.01, exc.stops(0, 1.0), t_out=t
    )
    scale = np.ptp(fc.force)
    # linear interpolation of z between 50 us samples: |dz| ~ z'' dt^2/8 ~ 1e-10 m, negligible
    assert np.max(np.abs(out[:, 3] - fc.force_gas)) / scale < 1e-4
    assert np.max(np.abs(out[:, 4] - fc.force_elements)) / scale < 1e-4


def test_friction_does_not_stall_the_force_coupled_integrator():
    # Why: a discontinuous Jenkins RHS made LSODA grind for 15 min. With the exact per-step
    # update the run with friction costs about what it costs without (steps within a factor 2).
    base = Harmonic(0.5e-3, 12.0)
    smooth = mass_on_base(reference(elements=BELLOWS[:1] + BELLOWS[2:]), base, 2.0)
    friction = mass_on_base(reference(elements=BELLOWS), base, 2.0)
    assert friction.steps < 2.0 * smooth.steps
    assert friction.rhs_evaluations < 2.0 * smooth.rhs_evaluations
