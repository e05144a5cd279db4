r"""The cycle energy balance of a periodic state, and where none can exist (docs/model.md, sections 3 and 8).

Over one period of a periodic state the internal energy of the gas returns to its value, so the
first law of the gas over the period (chamber equations (9), (10); the flows between chambers
carry their enthalpy from one chamber to another and cancel in the sum) reads

.. math:: \Delta U = W_{pV} + Q_{in} = 0, \qquad
   W_{pV} = \oint \sum_i p_i A_i\,dz, \quad Q_{in} = \oint \sum_i h A_{W,i}(T_a - T_i)\,dt:

the work done on the gas by the volume change equals the heat it lost through the walls,
:math:`Q_{out} = -Q_{in}`. The mechanical work of the spring over the period,
:math:`W_d = W_{gas} + W_{el}`, is that work on the gas plus what the bellows elements dissipated
(:math:`W_{el}`: their states repeat, so all their work is dissipated; it leaves the model as
heat of the bellows and does not enter the gas). The integrator carries :math:`W_{pV}`,
:math:`Q_{in}`, :math:`W_{gas}` and :math:`W_{el}` as quadratures of the state vector; a
state whose :math:`|W_{pV} + Q_{in}|` exceeds :data:`BALANCE_TOL` of the work of its cycle
is not a periodic state, whatever the residual of the period map says (:func:`cycle_balance`),
unless the residual of its energies accounts for the gain (the period map's residual times the
energy scale: a state found to that residual cannot resolve a smaller gain).

Where a group of chambers joined by valves has no heat path (:math:`h \sum_{i\in g} A_{W,i} = 0`)
and a valve open at rest throttles flow inside it, the throttling raises the gas's entropy every
cycle and nothing can remove it: no periodic state exists (:func:`no_periodic_state`). The
rig protocol (N cycles from rest) or a heat path are what is left to compute.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .thermal import WD_ROUNDOFF

__all__ = [
    "BALANCE_TOL",
    "CycleBalance",
    "NoPeriodicState",
    "cycle_balance",
    "gain_balance",
    "period_balance",
    "volume_work_scale",
    "unheated_groups",
    "RIG_PROTOCOL",
    "no_periodic_state",
    "check_heat_path",
]

#: largest relative residual :math:`|W_{pV} + Q_{in}|` / (work of the cycle) of a periodic state, beyond
#: the gain its period-map residual accounts for. The states of the reference LFD over 0.1-10 mm and
#: 0.1-100 Hz close it to 1.5e-9 .. 2.6e-4 (the shooting resolves the energies to its residual of the
#: state scale, the internal energy); a state without a heat path misses it by order 1 (the whole
#: dissipation stays in the gas: 3 mm at 2 Hz, 5.9 J of 5.9 J)
BALANCE_TOL = 1e-2


class NoPeriodicState(RuntimeError):
    """No periodic state exists for this model and protocol (raised before any shooting)."""


@dataclass(frozen=True)
class CycleBalance:
    r"""The energy balance of one period of a state [J] and its relative residual.

    ``gain`` :math:`W_{pV} + Q_{in}` (the energy the gas gained over the period, zero for a periodic
    state), ``work_on_gas`` :math:`W_{pV}` (work done on the gas by the volume change), ``heat_lost``
    :math:`-Q_{in}` (heat the gas lost through its walls), ``elements`` :math:`W_{el}` (dissipated
    by the bellows elements), ``work`` :math:`W_d = W_{gas} + W_{el}` (mechanical work done on the
    spring), ``residual`` :math:`|W_{pV} + Q_{in}|` over the work of the cycle (the largest of
    :math:`|W_{pV}|`, :math:`|Q_{in}|`, :math:`|W_d|` and the quadrature's round-off ``floor``),
    ``scale`` [J] that work, ``tol`` the tolerance it is held to, ``unresolved`` [J] the gain the state's
    periodicity residual accounts for (added to the allowance ``tol`` times the work). ``work_on_gas``,
    ``heat_lost`` and ``elements`` are NaN where only the gain was measured (:func:`gain_balance`).
    """

    gain: float
    work_on_gas: float
    heat_lost: float
    elements: float
    work: float
    residual: float
    tol: float = BALANCE_TOL
    scale: float = 0.0
    unresolved: float = 0.0

    @property
    def ok(self) -> bool:
        """The balance closes: the gain is within ``tol`` of the work plus what the periodicity residual leaves open."""
        return bool(np.isfinite(self.residual) and abs(self.gain) <= self.tol * self.scale + self.unresolved)

    def text(self) -> str:
        """One line: the terms of the balance and its residual against the tolerance."""
        if np.isnan(self.work_on_gas):
            return (
                f"energy balance of the cycle: the gas gained {self.gain:.4g} J over it, W_d = {self.work:.4g} J "
                f"(relative {self.residual:.3g})"
            )
        s = (
            f"cycle energy balance: work done on the gas {self.work_on_gas:.4g} J, heat it lost "
            f"{self.heat_lost:.4g} J (W_d {self.work:.4g} J, elements {self.elements:.4g} J), residual "
            f"{self.residual:.3g} (tolerance {self.tol:.3g})"
        )
        if not self.ok:
            s += (
                f": the gas gains {self.gain:.4g} J every cycle ({self.unresolved:.2g} J within the periodicity "
                f"residual), not a periodic state"
            )
        return s

    def summary(self) -> dict:
        """The residual and the terms [J] under their column names."""
        return {
            "energy_balance_residual": float(self.residual),
            "energy_gain_j": float(self.gain),
            "work_on_gas_j": float(self.work_on_gas),
            "heat_lost_j": float(self.heat_lost),
        }


def cycle_balance(w_pv, q_in, w_gas, w_el, floor=0.0, tol=BALANCE_TOL, unresolved=0.0) -> CycleBalance:
    r"""The balance of one period from its quadratures [J] (module docstring).

    Parameters
    ----------
    w_pv, q_in, w_gas, w_el : float
        :math:`W_{pV}`, :math:`Q_{in}`, :math:`W_{gas}`, :math:`W_{el}` over the period [J].
    floor : float
        Round-off of the quadratures [J] (:func:`volume_work_scale`): a smaller work of the cycle
        is measured against it.
    tol : float
        Relative tolerance (:data:`BALANCE_TOL`).
    unresolved : float
        The gain [J] the state's periodicity residual accounts for (:func:`period_balance`).
    """
    w_pv, q_in, w_gas, w_el = (float(v) for v in (w_pv, q_in, w_gas, w_el))
    work = w_gas + w_el
    scale = max(abs(w_pv), abs(q_in), abs(work), float(floor))
    residual = abs(w_pv + q_in) / scale if scale > 0 else 0.0
    return CycleBalance(
        gain=w_pv + q_in,
        work_on_gas=w_pv,
        heat_lost=-q_in,
        elements=w_el,
        work=work,
        residual=residual if np.isfinite(residual) else float("inf"),
        tol=tol,
        scale=scale,
        unresolved=float(unresolved),
    )


def gain_balance(gained, work, floor=0.0, tol=BALANCE_TOL) -> CycleBalance:
    """The balance of a cycle not claimed periodic (the rig protocol): the energy the gas ``gained`` over it [J].

    By the first law ``gained`` is :math:`W_{pV} + Q_{in}` of the cycle, whose terms are not integrated
    separately there (``work_on_gas`` and ``heat_lost`` NaN); the residual is measured against the
    mechanical work ``work`` of the cycle (:math:`W_d`) or ``floor``.
    """
    gained, work = float(gained), float(work)
    scale = max(abs(gained), abs(work), float(floor))
    residual = abs(gained) / scale if scale > 0 else 0.0
    return CycleBalance(
        gain=gained,
        work_on_gas=float("nan"),
        heat_lost=float("nan"),
        elements=float("nan"),
        work=work,
        residual=residual if np.isfinite(residual) else float("inf"),
        tol=tol,
        scale=scale,
    )


def volume_work_scale(model, z, pressure) -> float:
    r"""Round-off of the quadrature of :math:`W_{pV}` [J]: ``WD_ROUNDOFF`` times :math:`4\hat z\max_t\sum_i|p_i A_i|`.

    ``z`` [m] and ``pressure`` [Pa] (one column per chamber) are samples over the period; the
    quadrature integrates :math:`\sum_i p_i A_i \dot z` (absolute pressures), whose static and
    reversible parts cancel over the period (:func:`~airspring.analysis.thermal.wd_roundoff`).
    """
    z = np.asarray(z, float)
    areas = np.column_stack([np.broadcast_to(c.displacement_area(z), z.shape) for c in model.chambers])
    gross = float(np.max(np.abs(np.asarray(pressure, float) * areas).sum(axis=1)))
    return WD_ROUNDOFF * 4.0 * 0.5 * float(np.ptp(z)) * gross


def period_balance(model, lay, y_end, z, pressure, periodicity=0.0, tol=BALANCE_TOL) -> CycleBalance:
    """:func:`cycle_balance` of a period integrated with its quadratures from zero.

    ``y_end`` is its end state and ``lay`` the state layout; ``z`` [m] and ``pressure`` [Pa] the
    samples over the period; ``periodicity`` the residual of the period map relative to the state
    scales (the energies' scale is the internal energy at rest,
    :func:`~airspring.numerics.solve.state_scales`), so that the gain it accounts for is
    ``periodicity`` times the gas's energy at rest -- where the energies were in the residual.
    """
    if not model.exchanges_heat:
        periodicity = 0.0  # the shooting holds the energy fixed and leaves it out of its residual
    u_rest = float(model.initial_masses().sum() * model.gas.cv * model.initial_temperature)
    return cycle_balance(
        y_end[lay["w_pv"]],
        y_end[lay["q_in"]],
        y_end[lay["w_gas"]],
        y_end[lay["w_elements"]],
        floor=volume_work_scale(model, z, pressure),
        tol=tol,
        unresolved=float(periodicity) * u_rest,
    )


def unheated_groups(model) -> list[list[str]]:
    """The chamber names of every group that a valve open at rest throttles inside and that has no heat path.

    A group is the chambers joined by valves (:func:`~airspring.analysis.linear.chamber_groups`);
    it has a heat path where its chambers' steady heat conductances to the ambient sum to more than 0
    (:meth:`~airspring.model.LFD.chamber_heat_conductances`; :math:`h \\sum_{i\\in g} A_{W,i}` for the constant
    law). A valve counts when its small-signal conductance at rest is positive (a pressure-limiting valve
    without leak may never open: the cycle balance of its state decides).
    """
    from .linear import chamber_groups

    groups = chamber_groups(model)
    conductance = model.chamber_heat_conductances()
    out = []
    for g in np.unique(groups):
        members = np.flatnonzero(groups == g)
        if conductance[members].sum() > 0:
            continue
        throttled = [
            v
            for v in model.valves
            if groups[v.between[0]] == g
            and v.small_signal_conductance(model.gas, model.initial_pressure, model.initial_temperature) > 0
        ]
        if throttled:
            out.append([model.chamber_names[i] for i in members])
    return out


#: what to compute instead of a periodic state that does not exist: the rig's cycles from rest
RIG_PROTOCOL = "the rig protocol (N cycles from rest: --cycles N, protocol='cycles')"


def no_periodic_state(model, instead=RIG_PROTOCOL) -> str:
    """Why no periodic state exists (:func:`unheated_groups`), with what to do instead; empty where one may.

    ``instead`` names the computation left without a heat path (default :data:`RIG_PROTOCOL`).
    """
    groups = unheated_groups(model)
    if not groups:
        return ""
    names = "; ".join("(" + ", ".join(g) + ")" for g in groups)
    return (
        f"no periodic state exists: chamber group {names} dissipates in its valves but has no heat path "
        f"(heat transfer coefficient {model.heat_transfer_coefficient:g} W/(m^2 K) times its wall area is 0), "
        f"so the gas gains the dissipated work every cycle; use {instead} or give the group a heat path "
        f"([heat_transfer] coefficient > 0 and a wall_area on its chambers)"
    )


def check_heat_path(model) -> None:
    """Raise :class:`NoPeriodicState` where :func:`no_periodic_state` says none exists."""
    why = no_periodic_state(model)
    if why:
        raise NoPeriodicState(why)
