"""Models built in Python for the physics tests (the reference LFD of examples/lfd_2chamber.toml, and variants)."""

from airspring.model import LFD
from airspring.physics.geometry import AreaTable, Chamber
from airspring.physics.valves import LinearValve, OrificeValve

KAPPA, R, T0, P0, PA = 1.4, 287.05, 293.15, 9e5, 1e5
V1 = V2 = 1.5e-3
A1, A2 = 0.02, -0.012
AW = 0.08


def reference(h=20.0, area=4e-6, alpha=1.0, valve=None, elements=(), **kw):
    """The reference two-chamber LFD (examples/lfd_2chamber.toml), built in Python."""
    c = AreaTable.constant
    chambers = [Chamber("upper", V1, c(A1), c(A1), AW), Chamber("lower", V2, c(A2), c(A2), AW)]
    valve = valve or OrificeValve(between=("upper", "lower"), area=area, discharge_coefficient=alpha)
    return LFD(
        chambers=chambers,
        valves=[valve],
        elements=elements,
        initial_pressure=P0,
        ambient_pressure=PA,
        initial_temperature=T0,
        ambient_temperature=T0,
        heat_transfer_coefficient=h,
        **kw,
    )


def c0_closed():
    """Eq. (1): open-valve adiabatic stiffness [N/m]."""
    return KAPPA * P0 * (A1 + A2) * (A1 + A2) / (V1 + V2)


def cinf_closed():
    """Eq. (5): closed-valve stiffness [N/m]."""
    return KAPPA * P0 * (A1 * A1 / V1 + A2 * A2 / V2)


def conductance_for_f0(f0):
    """Linear-valve conductance G [kg/(s Pa)] giving the Zener tuning frequency f0 [Hz]."""
    import math

    tau = 1.0 / (2 * math.pi * f0)
    return V1 * V2 / (KAPPA * R * T0 * tau * (V1 + V2))


def linear_reference(f0=1.0, h=0.0, **kw):
    return reference(h=h, valve=LinearValve(between=("upper", "lower"), conductance=conductance_for_f0(f0)), **kw)
