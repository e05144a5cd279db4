"""Synthetic identification data made by the model in the tests: rig records, pleat tests, DMA tables.

The same recipe as the bundled ``tests/data`` (README there): periodic state of the whole LFD
sampled at 200 points per cycle over 3 cycles (rig), the bellows force alone at 0.5 Hz with 400
points per cycle (pleat test), the closed-form storage stiffness and loss angle of spring +
Maxwell (DMA), then seeded Gaussian noise at the bundled levels. Everything is synthetic.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from airspring.analysis.harmonic import characterize
from airspring.identification.pleat import bellows_force
from airspring.io.config import build_model, load_toml, merge_fragment
from airspring.io.records import Record
from airspring.physics.elements import Masing, Maxwell, Spring

ROOT = Path(__file__).resolve().parents[1]
#: noise levels of the bundled synthetic data (1 sigma)
RIG_NOISE = (2.0, 2e-6)  # force [N], displacement [m]
PLEAT_NOISE = (0.5, 1e-6)
DMA_NOISE = (0.003, 0.05)  # relative K', loss angle [deg]
DMA_FREQUENCIES = np.logspace(-1, np.log10(50), 25)  # [Hz]
HEADER = "synthetic record made by the tests from a known model"


def lfd(alpha: float, h: float, elements=()):
    """The reference configuration (examples/lfd_2chamber.toml) with discharge coefficient, wall heat transfer and
    bellows."""
    data = merge_fragment(
        load_toml(ROOT / "examples" / "lfd_2chamber.toml"),
        {"valve": {"discharge_coefficient": alpha}, "heat_transfer": {"coefficient": f"{h} W/(m^2*K)"}},
    )
    return build_model(data).replace(elements=tuple(elements))


def _noisy(t, z, force, noise, rng):
    sf, sz = noise
    return Record(t, z + sz * rng.standard_normal(z.size), force + sf * rng.standard_normal(z.size), header=HEADER)


def rig_records(model, amplitudes, frequencies, seed, noise=RIG_NOISE, samples=200, cycles=3):
    """Periodic-state rig records of ``model`` at every amplitude [m] x frequency [Hz], with noise."""
    rng = np.random.default_rng(seed)
    out = []
    for a in amplitudes:
        for f in frequencies:
            r = characterize(model, a, f, samples=samples)
            assert r.converged, (a, f)
            t = np.arange(cycles * samples) / (samples * f)
            out.append(_noisy(t, np.tile(r.z, cycles), np.tile(r.force, cycles), noise, rng))
    return out


def pleat_records(
    spring: float,
    masing: Masing,
    maxwell: Maxwell,
    amplitudes,
    seed,
    frequency=0.5,
    noise=PLEAT_NOISE,
    samples=400,
    cycles=3,
):
    """Double rolling pleat tests: the bellows force alone (spring [N/m] + Masing + Maxwell) at ``frequency``."""
    rng = np.random.default_rng(seed)
    out = []
    for a in amplitudes:
        t = np.arange(cycles * samples) / (samples * frequency)
        z = a * np.sin(2 * np.pi * frequency * t)
        out.append(_noisy(t, z, bellows_force(t, z, 1.0 / frequency, spring, masing, maxwell), noise, rng))
    return out


def dma_table(spring: float, maxwell: Maxwell, seed, frequencies=DMA_FREQUENCIES, noise=DMA_NOISE):
    """(frequency [Hz], K' [N/m], loss angle [rad]) of spring + Maxwell, with noise."""
    rng = np.random.default_rng(seed)
    m = Maxwell(maxwell.stiffness, maxwell.relaxation_time, elastic_stiffness=spring)
    k1 = m.storage_stiffness(frequencies)
    delta = np.arctan2(m.loss_stiffness(frequencies), k1)
    return (
        frequencies,
        k1 * (1 + noise[0] * rng.standard_normal(k1.size)),
        delta + np.deg2rad(noise[1]) * rng.standard_normal(k1.size),
    )


def bellows(spring: float, masing: Masing, maxwell: Maxwell):
    """The bellows elements in parallel: spring, Masing, Maxwell (branches only)."""
    return [Spring(spring), masing, Maxwell(maxwell.stiffness, maxwell.relaxation_time)]
