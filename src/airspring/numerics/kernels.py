r"""Compiled right-hand side, force and outputs of a system of struts on a mechanics (docs/model.md, sections 3-6; paper eqs. (7)-(17)).

A system (:mod:`airspring.numerics.blocks`) is one mechanics and one or more struts, each an LFD
network attached to the mechanics by its own compression :math:`z_s` and rate :math:`\dot z_s`.
It is packed once (:func:`pack_system`, :func:`pack` for one strut) into :class:`KernelParams`: one
float array ``f`` and one integer array ``i`` (SI values, and the headers of the blocks, read by
the named slots of :mod:`airspring.numerics.blocks`). Compiled functions receive just these two
arrays, which keeps a call cheap (numba reference-counts every array argument).

The strut kernels (:func:`gas_rhs`, :func:`gas_jacobian`, :func:`element_force`, ...) take the
strut's header index ``sh`` (:func:`~airspring.numerics.header.strut_header`) and its compression
``z`` and rate ``zdot`` as inputs (they do not know where they come from), so the same kernel
serves a prescribed stroke, a quarter car and a full car.

State vector (:meth:`System.layout`)::

    y = [ <strut 0: m_1..m_n, U_1..U_n, q_1..q_nq>, <strut 1: ...>, ..., <mechanical states>,
          <strut 0: W_pV, Q_in, W_gas, W_el>, <strut 1: ...>, ..., <mechanical quadratures> ]

``m_i`` mass [kg], ``U_i = m_i c_v T_i`` internal energy [J], ``q_k`` Maxwell branch forces [N];
a strut's quadratures [J] (:data:`~airspring.numerics.blocks.STRUT_QUADRATURES`) are the work done
on the gas by the volume change :math:`\int \sum_i p_i A_i \dot z\,dt`, the heat into the gas
:math:`\int \sum_i \dot Q_i\,dt`, and the mechanical work of the gas force and of the bellows
elements, :math:`\int F\,\dot z\,dt`. With (m, U) as states each strut's total mass and
:math:`U - W_{pV} - Q_{in}` are linear invariants: the integrator conserves them to round-off.

The mechanics (:mod:`airspring.numerics.mechanics`) gives each strut's compression and moves by
the struts' forces :math:`F_s = F_{gas,s} + F_{el,s}`; each declares its states, floats, scales,
quadratures, outputs and number of struts in its own module, and the compiled dispatch on the
mode is generated from those declarations.

Jenkins elements (Coulomb, Masing) are not ODE states: each strut's history ``[f_1..f_nj, z_0]``
(forces at the compression ``z_0`` where the current step began, at ``hist[ip[sh + ST_HISTORY]]``)
is updated exactly at the end of every accepted step,
:math:`f \leftarrow \mathrm{clip}(f + k\,\Delta z, \pm F_s)`, so the right-hand side stays
continuous (Lipschitz) and the integrator never stalls on a stick-slip switch.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 3-6.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from .._jit import compiled

from ..physics.elements import jenkins_force, jenkins_stiffness
from ..physics.gas import critical_pressure_ratio, pressure_from_energy, temperature_from_energy
from ..physics.geometry import table_integral, table_slope, table_value
from ..physics.heat import CONSTANT, wall_heat_flow
from ..physics.valves import (
    LINEAR,
    ORIFICE,
    PRESSURE_LIMITING,
    psi_given_critical,
    valve_mass_flow_fast,
    valve_mass_flow_partials,
)
from . import blocks
from . import mechanics as _mechanics
from ._slots import (
    EX_SIZE,
    SF_AMBIENT_PRESSURE,
    SF_AMBIENT_TEMPERATURE,
    SF_CRITICAL_RATIO,
    SF_DAMPING,
    SF_GAS_CONSTANT,
    SF_KAPPA,
    SF_STIFFNESS,
    SO_FORCE,
    SO_FORCE_ELEMENTS,
    SO_FORCE_GAS,
    SO_PRESSURE,
    SO_Z,
    SO_ZDOT,
    SQ_Q_IN,
    SQ_W_ELEMENTS,
    SQ_W_GAS,
    SQ_W_PV,
    ST_BEARING_AREA,
    ST_BEARING_KNOTS,
    ST_BEARING_Z,
    ST_CHAMBERS,
    ST_DAMPER_FORCE,
    ST_DAMPER_KNOTS,
    ST_DAMPER_VELOCITY,
    ST_DISPLACEMENT_AREA,
    ST_DISPLACEMENT_INTEGRAL,
    ST_DISPLACEMENT_KNOTS,
    ST_DISPLACEMENT_Z,
    ST_ENERGY,
    ST_FLOATS,
    ST_FRICTION_SWITCHES,
    ST_HISTORY,
    ST_JENKINS,
    ST_JENKINS_SLIP,
    ST_JENKINS_STIFFNESS,
    ST_MASS,
    ST_MAXWELL,
    ST_MAXWELL_FORCE,
    ST_MAXWELL_STIFFNESS_RATE,
    ST_MAXWELL_TAU,
    ST_OUTPUTS,
    ST_QUADRATURES,
    ST_SCHEDULE_AREA,
    ST_SCHEDULE_KNOTS,
    ST_SCHEDULE_STRIDE,
    ST_SCHEDULE_TIME,
    ST_SWITCHES,
    ST_TABLE_STRIDE,
    ST_VALVE_FROM,
    ST_VALVE_LAW,
    ST_VALVE_PARAMETERS,
    ST_VALVE_TO,
    ST_VALVES,
    ST_VOLUME,
    ST_WALL_AREA,
    ST_SIZE,
    SYS_EXCITATION_COEFFICIENTS,
    SYS_EXCITATION_KIND,
    SYS_EXCITATION_KNOTS,
    SYS_EXCITATION_TIMES,
    SYS_EXCITATION_TRACKS,
    SYS_JENKINS,
    SYS_MECH_FLOATS,
    SYS_MECH_INTS,
    SYS_MECH_OUTPUTS,
    SYS_MECH_QUADRATURES,
    SYS_MECH_STATES,
    SYS_MODE,
    SYS_N_DYNAMIC,
    SYS_STRUT_HEADERS,
    SYS_STRUTS,
    SYS_SIZE,
    SYS_SWITCHES,
    SYS_VALVE_SWITCHES,
    VP_AREA,
    VP_CONDUCTANCE,
    VP_DISCHARGE_COEFFICIENT,
    VP_LAMINAR_PRESSURE_RATIO,
    VP_LEAK_AREA,
    VP_MAX_AREA,
    VP_OPENING_PRESSURE,
    VP_AREA_RESILIENCE,
    VP_PSI_LAMINAR,
    VP_SIZE,
    VS_FULL_OPEN,
    VS_LAMINAR,
    VS_OPENING,
    VS_REVERSAL,
    VS_SIZE,
    HT_COEFFICIENT,
    HT_CONDUCTIVITY,
    HT_LENGTH_FACTOR,
    HT_OUTER_CONDUCTANCE,
    HT_SIZE,
    HT_STEADY_NUSSELT,
    HT_WALL_CAPACITY,
    ST_HEAT_LAW,
    ST_HEAT_MODES,
    ST_HEAT_PARAMETERS,
    ST_HEAT_POLES,
    ST_HEAT_RESIDUES,
    ST_HEAT_STATE,
    ST_HEAT_STATES,
    ST_HEAT_STRIDE,
    ST_STATES_END,
    ST_WALL_STATE,
    ST_WALL_STATES,
    ST_CONTROLS,
    ST_VALVE_CONTROL,
    ST_CONTROL_PARAMETERS,
    ST_CONTROL_SWITCHES,
    ST_CONTROL_STATES,
    CT_SIZE,
    CT_ON_AREA,
    CT_OFF_AREA,
    CT_TIME_CONSTANT,
    CT_W_BB,
    CT_W_BW,
    CT_W_WW,
    ST_LEVEL,
    ST_LEVEL_PARAMETERS,
    ST_LEVEL_CHAMBER,
    ST_LEVEL_SWITCHES,
    ST_LEVEL_STATES,
    LC_HEIGHT,
    LC_DEAD_BAND,
    LC_FILL_RATE,
    LC_BLEED_RATE,
    LC_DELAY,
    LS_HEIGHT,
    LS_AIR_FED,
    LS_ENTHALPY_FED,
    LS_SIZE,
    CT_SECTIONS,
    CT_SECTION_GAIN,
    CT_THRESHOLD,
    CT_ENVELOPE_TIME,
    ST_CONTROL_FILTERS,
    ST_CONTROL_FILTER_OFFSET,
    ST_CONTROL_FILTER_COEFFICIENTS,
)
from .header import HARMONIC, SAMPLED, excitation, excitation_acceleration, strut_header  # noqa: F401
from .mechanics import _dispatch as mech

__all__ = [
    "LEVEL_OUTPUTS",
    "level_flows",
    "level_rhs",
    "level_partials",
    "level_switches",
    "level_scales",
    "KernelParams",
    "System",
    "StrutLayout",
    "layout",
    "pack",
    "pack_system",
    "system_rhs",
    "system_jacobian",
    "system_output",
    "system_accept",
    "jacobian_signs",
    "fd_jacobian_columns",
    "system_derivatives",
    "system_switches",
    "switch_count",
    "mechanics_switches",
    "switch_floors",
    "N_SWITCHES",
    "n_outputs",
    "output_count",
    "output_fields",
    "update_jenkins",
    "PRESCRIBED",
    "MASS_ON_BASE",
    "QUARTER_CAR",
    "MULTIBODY",
    "N_QUADRATURES",
    "OUTPUT_FIXED",
    "HARMONIC",
    "SAMPLED",
    "chamber_heat_rhs",
    "strut_heat_exchange",
    "wall_temperature",
    "control_rhs",
    "control_signal",
    "control_filter_rhs",
    "control_filter_partials",
    "filter_states",
    "filter_scales",
]

#: number of quadrature states of a strut (the mechanics may add its own)
N_QUADRATURES = blocks.STRUT_QUADRATURES.size
#: fixed output columns of a strut before its pressures and temperatures (then the mechanics' outputs)
OUTPUT_FIXED = blocks.STRUT_OUTPUT.names[:SO_PRESSURE]
#: switching functions per valve (:func:`system_switches`, :data:`~airspring.numerics.blocks.VALVE_SWITCHES`)
N_SWITCHES = VS_SIZE
#: output columns of a strut's level controller (:mod:`airspring.physics.level`): its filtered height [m], its
#: commanded net mass flow [kg/s], the strut's air mass [kg], the net air mass and enthalpy fed [kg, J]
LEVEL_OUTPUTS = ("level_height", "level_flow", "air_mass", "air_fed", "enthalpy_fed")

#: How the compressions are obtained (:mod:`airspring.numerics.mechanics`): prescribed by the excitation,
#: from a mass carried by the LFD whose base follows the excitation (``z = u - x``), a quarter car on a road
#: (``z = z_eq + x_w - x_b``), or a multibody vehicle (a half car, a full car, a bogie: ``z_s = z_eq,s + g_s x``).
PRESCRIBED = _mechanics.prescribed.CODE
MASS_ON_BASE = _mechanics.mass_on_base.CODE
QUARTER_CAR = _mechanics.quarter_car.CODE
MULTIBODY = _mechanics.multibody.CODE


class KernelParams(NamedTuple):
    """The packed system (all SI): float array ``f`` and integer array ``i``; built by :func:`pack_system`.

    The properties ``n``, ``nq``, ``nj`` are those of the first strut; ``layout``, ``n_outputs`` and
    ``mechanics`` those of a one-strut system on a fixed mechanics (:func:`layout`); a system of several
    struts is described by its :class:`System`.
    """

    f: np.ndarray
    i: np.ndarray

    def _strut(self, slot: int) -> int:
        return int(self.i[int(self.i[SYS_STRUT_HEADERS]) + slot])

    @property
    def n(self) -> int:
        return self._strut(ST_CHAMBERS)

    @property
    def nq(self) -> int:
        return self._strut(ST_MAXWELL)

    @property
    def nj(self) -> int:
        return self._strut(ST_JENKINS)

    @property
    def mode(self) -> int:
        return int(self.i[SYS_MODE])

    @property
    def mechanics(self):
        """The :class:`~airspring.numerics.mechanics.MechanicsSpec` of the mode."""
        return _mechanics.spec(self.mode)

    def _one_strut(self, what):
        if int(self.i[SYS_STRUTS]) != 1 or hasattr(self.mechanics.module, "build"):
            raise TypeError(
                f"KernelParams.{what}: a system of {int(self.i[SYS_STRUTS])} strut(s) on the "
                f"{self.mechanics.name!r} mechanics is described by its System (pack_system)"
            )

    @property
    def n_heat(self) -> int:
        """Heat-law states of the first strut (:mod:`airspring.physics.heat`)."""
        return self._strut(ST_WALL_STATES) - self._strut(ST_HEAT_STATES)

    @property
    def n_walls(self) -> int:
        """Wall temperatures that are states in the first strut."""
        return self._strut(ST_CONTROL_STATES) - self._strut(ST_WALL_STATES)

    @property
    def n_control(self) -> int:
        """Controlled valve areas that are states in the first strut (:mod:`airspring.physics.control`)."""
        return self._strut(ST_CONTROL_FILTERS) - self._strut(ST_CONTROL_STATES)

    @property
    def n_filter(self) -> int:
        """Filter states of the first strut's frequency-selective controllers (band-pass sections, envelopes)."""
        return self._strut(ST_LEVEL_STATES) - self._strut(ST_CONTROL_FILTERS)

    @property
    def n_level(self) -> int:
        """Level controllers of the first strut, 0 or 1 (:mod:`airspring.physics.level`)."""
        return self._strut(ST_LEVEL)

    @property
    def layout(self) -> dict:
        """Index ranges of the state vector (:func:`layout`)."""
        self._one_strut("layout")
        return layout(
            self.n, self.nq, self.mode, self.n_heat, self.n_walls, self.n_control, nf=self.n_filter, nl=self.n_level
        )

    @property
    def n_outputs(self) -> int:
        self._one_strut("n_outputs")
        return n_outputs(self.n, self.mode, self.n_control, self.n_level)

    @property
    def heat_exchange(self) -> float:
        """Steady heat flow per kelvin between the walls and the gas of the first strut, :math:`\\sum_i H_i(0)` [W/K]."""
        return strut_heat_exchange(self.f, self.i, int(self.i[SYS_STRUT_HEADERS]))


def strut_heat_exchange(f, ip, sh) -> float:
    """:math:`\\sum_i H_i(0)` [W/K] of the strut whose header is at ``ip[sh]``: the steady heat flow per kelvin
    between its walls and its gas (constant law :math:`h A_W`, conduction :math:`\\hat h_0 \\lambda A_W^2/(c_g^2 V)`)."""
    total = 0.0
    for r in range(int(ip[sh + ST_CHAMBERS])):
        o = int(ip[sh + ST_HEAT_PARAMETERS]) + r * HT_SIZE
        aw, v = float(f[ip[sh + ST_WALL_AREA] + r]), float(f[ip[sh + ST_VOLUME] + r])
        if int(ip[ip[sh + ST_HEAT_LAW] + r]) == CONSTANT:
            total += f[o + HT_COEFFICIENT] * aw
        else:
            total += f[o + HT_STEADY_NUSSELT] * f[o + HT_CONDUCTIVITY] * aw * aw / (f[o + HT_LENGTH_FACTOR] ** 2 * v)
    return float(total)


@dataclass(frozen=True)
class StrutLayout:
    """Where one strut lives in the packed system: its sizes and its spans of y, hist and the output row."""

    n: int  # chambers
    nq: int  # Maxwell branches
    nj: int  # Jenkins elements
    valves: int
    states: slice  # its masses, energies, Maxwell forces, heat-law states and wall temperatures in y
    quadratures: int  # its first quadrature in y (STRUT_QUADRATURES)
    history: slice  # its Jenkins histories in hist (forces, then z_0)
    outputs: int  # its first output column (STRUT_OUTPUT, then p and T per chamber)
    nh: int = 0  # heat-law states (airspring.physics.heat)
    nw: int = 0  # wall temperatures that are states
    nc: int = 0  # controlled valve areas (airspring.physics.control)
    nf: int = 0  # their band-pass filters' states (a frequency-selective controller's)
    nl: int = 0  # level controllers, 0 or 1 (airspring.physics.level)

    @property
    def mass(self) -> slice:
        return slice(self.states.start, self.states.start + self.n)

    @property
    def energy(self) -> slice:
        return slice(self.states.start + self.n, self.states.start + 2 * self.n)

    @property
    def maxwell(self) -> slice:
        return slice(self.states.start + 2 * self.n, self.states.start + 2 * self.n + self.nq)

    @property
    def heat(self) -> slice:
        return slice(self.maxwell.stop, self.maxwell.stop + self.nh)

    @property
    def wall(self) -> slice:
        return slice(self.heat.stop, self.heat.stop + self.nw)

    @property
    def control(self) -> slice:
        return slice(self.wall.stop, self.wall.stop + self.nc)

    @property
    def filter(self) -> slice:
        """The band-pass filter states of its frequency-selective controllers."""
        return slice(self.control.stop, self.control.stop + self.nf)

    @property
    def level(self) -> slice:
        """The level controller's states (:data:`~airspring.numerics.blocks.LEVEL_STATES`)."""
        return slice(self.control.stop, self.states.stop)


@dataclass(frozen=True)
class System:
    """A packed system: the arrays (:attr:`P`), the models of its struts, its mechanics block, and where everything is.

    Built by :func:`pack_system`. ``layout`` names every span of the state vector: per strut ``s``
    ``strut<s>.mass``, ``.energy``, ``.maxwell``, ``.heat`` (the heat-law states [K]), ``.wall`` (the wall
    temperatures that are states [K]), ``.control`` (the controlled valves' areas [m^2]), ``.level`` (a level
    controller's filtered height [m], air mass [kg] and enthalpy [J] fed), ``.w_pv``, ``.q_in``, ``.w_gas``, ``.w_elements``; the
    mechanical states ``mechanics.<name>`` and quadratures by name; ``mechanics``, ``n_dynamic`` and ``size``.
    """

    P: KernelParams
    models: tuple
    mechanics: object  # a MechanicsBlock
    struts: tuple  # StrutLayout per strut
    n_dynamic: int
    size: int

    @property
    def layout(self) -> dict:
        m0 = self.struts[-1].states.stop
        out = {"mechanics": slice(m0, m0 + len(self.mechanics.states)), "n_dynamic": self.n_dynamic, "size": self.size}
        for s, st in enumerate(self.struts):
            out.update(
                {
                    f"strut{s}.mass": st.mass,
                    f"strut{s}.energy": st.energy,
                    f"strut{s}.maxwell": st.maxwell,
                    f"strut{s}.heat": st.heat,
                    f"strut{s}.wall": st.wall,
                    f"strut{s}.control": st.control,
                    f"strut{s}.filter": st.filter,
                    f"strut{s}.level": st.level,
                }
            )
            for k, name in enumerate(blocks.STRUT_QUADRATURES.names):
                out[f"strut{s}.{name}"] = st.quadratures + k
        for k, (name, _) in enumerate(self.mechanics.states):
            out[f"mechanics.{name}"] = m0 + k
        q0 = self.struts[-1].quadratures + N_QUADRATURES
        for k, name in enumerate(self.mechanics.quadratures):
            out[name] = q0 + k
        return out

    @property
    def n_outputs(self) -> int:
        return len(self.output_names())

    def output_names(self) -> list:
        """Names of the columns of a :func:`system_output` row: ``strut<s>.<slot>`` (pressures, gas and wall
        temperatures per chamber name), then the mechanics' outputs."""
        names = []
        for s, (st, model) in enumerate(zip(self.struts, self.models)):
            names += [f"strut{s}.{n}" for n in OUTPUT_FIXED]
            names += [f"strut{s}.pressure.{c.name}" for c in model.chambers]
            names += [f"strut{s}.temperature.{c.name}" for c in model.chambers]
            names += [f"strut{s}.wall_temperature.{c.name}" for c in model.chambers]
            names += [f"strut{s}.valve_area.{c.valve}" for c in model.controls]
            names += [f"strut{s}.valve_command.{c.valve}" for c in model.controls]
            if model.level_control is not None:
                names += [f"strut{s}.{name}" for name in LEVEL_OUTPUTS]
        return names + list(self.mechanics.outputs)

    def history(self, z0) -> np.ndarray:
        """Jenkins histories with no stress in the bellows, each strut's started at its compression ``z0[s]`` [m]."""
        z0 = np.broadcast_to(np.asarray(z0, float), (len(self.struts),))
        hist = np.zeros(sum(st.nj + 1 for st in self.struts))
        for st, z in zip(self.struts, z0):
            hist[st.history.stop - 1] = z
        return hist

    def rest_state(self) -> np.ndarray:
        """Every strut's chambers at their initial pressure and temperature at z = 0, the mechanics at rest."""
        y = np.zeros(self.size)
        for st, model in zip(self.struts, self.models):
            m = model.initial_masses()
            y[st.mass] = m
            y[st.energy] = m * model.gas.cv * model.initial_temperature
            y[st.wall] = model.initial_temperature
            y[st.control] = [c.off_area for c in model.controls]
            y[st.level] = 0.0  # the filtered height at z = 0, nothing fed yet
        return y

    def scales(self, length_scale: float = 1e-3) -> np.ndarray:
        """Typical magnitude of every state (:func:`~airspring.numerics.solve.state_scales`, strut by strut)."""
        s = np.empty(self.size)
        energy = 0.0
        for st, model in zip(self.struts, self.models):
            m = model.initial_masses()
            u = m * model.gas.cv * model.initial_temperature
            s[st.mass] = m.sum() / st.n
            s[st.energy] = u.sum() / st.n
            branches = sum(abs(c) for c, _ in model.primitives.maxwell) * length_scale
            s[st.maxwell] = max(abs(model.static_force(0.0)), branches, 1.0)
            s[st.heat] = model.initial_temperature
            s[st.wall] = model.initial_temperature
            s[st.control] = [max(c.on_area, c.off_area) for c in model.controls]
            s[st.filter] = filter_scales(model)
            s[st.level] = level_scales(model, length_scale)
            energy += u.sum()
        lay = self.layout
        s[lay["mechanics"]] = self.mechanics.scales(length_scale)
        s[self.n_dynamic :] = energy
        return s


def level_scales(model, length_scale: float) -> list:
    """Typical magnitudes of the level controller's states: ``length_scale`` [m], the air mass [kg] and its
    internal energy [J] (none without a controller)."""
    if model.level_control is None:
        return []
    m = model.initial_masses()
    return [length_scale, float(m.sum()), float((m * model.gas.cv * model.initial_temperature).sum())]


def layout(
    n: int, nq: int, mode: int = PRESCRIBED, nh: int = 0, nw: int = 0, nc: int = 0, nf: int = 0, nl: int = 0
) -> dict:
    """Index ranges of the state vector of a one-strut system on the fixed mechanics ``mode``.

    ``mass``, ``energy``, ``maxwell``, ``heat`` (``nh`` heat-law states), ``wall`` (``nw`` wall
    temperatures), ``control`` (``nc`` controlled valve areas), ``filter`` (``nf`` states of their band-pass
    filters), ``level`` (``nl`` level controllers' states), ``mechanics`` (slices), ``n_dynamic`` (the states
    the right-hand side depends on), the LFD quadratures ``w_pv``, ``q_in``, ``w_gas``, ``w_elements``,
    then one index per quadrature of the mechanics (by its name) and every mechanical state by its
    name (``mechanics.<name>``), and ``size``.
    """
    sp = _mechanics.spec(mode)
    m0 = 2 * n + nq + nh + nw + nc + nf + LS_SIZE * nl
    q0 = m0 + sp.n_states
    out = {
        "mass": slice(0, n),
        "energy": slice(n, 2 * n),
        "maxwell": slice(2 * n, 2 * n + nq),
        "heat": slice(2 * n + nq, 2 * n + nq + nh),
        "wall": slice(2 * n + nq + nh, 2 * n + nq + nh + nw),
        "control": slice(2 * n + nq + nh + nw, 2 * n + nq + nh + nw + nc),
        "filter": slice(2 * n + nq + nh + nw + nc, 2 * n + nq + nh + nw + nc + nf),
        "level": slice(2 * n + nq + nh + nw + nc + nf, m0),
        "mechanics": slice(m0, q0),
        "n_dynamic": q0,
    }
    for k, name in enumerate(blocks.STRUT_QUADRATURES.names):
        out[name] = q0 + k
    for k, (name, _) in enumerate(sp.states):
        out[f"mechanics.{name}"] = m0 + k
    for k, name in enumerate(sp.quadratures):
        out[name] = q0 + N_QUADRATURES + k
    out["size"] = q0 + N_QUADRATURES + len(sp.quadratures)
    return out


def _damper_table(tables):
    """One force-velocity table [m/s], [N] that is the sum of the given ones (all held beyond their ends).

    Held piecewise-linear interpolants summed are piecewise linear on the union of the knots and
    held beyond it, so the sum is exact.
    """
    if not tables:
        return np.zeros(0), np.zeros(0)
    v = np.unique(np.concatenate([np.asarray(t[0], float) for t in tables]))
    force = sum(np.interp(v, np.asarray(t[0], float), np.asarray(t[1], float)) for t in tables)
    return v, np.asarray(force, float)


class _Arena:
    """A growing packed array whose named blocks are appended and remembered by their offsets."""

    def __init__(self, size: int, dtype):
        self.parts, self.pos, self.dtype = [np.zeros(size, dtype)], size, dtype

    def add(self, values) -> int:
        values = np.asarray(values, self.dtype).ravel()
        at = self.pos
        self.parts.append(values)
        self.pos += len(values)
        return at

    def array(self) -> np.ndarray:
        out = np.concatenate(self.parts)
        return out


def _pad_rows(rows, width) -> np.ndarray:
    """Tables of different lengths as one (len(rows), width) block, each row zero-padded."""
    out = np.zeros((len(rows), width))
    for r, row in enumerate(rows):
        out[r, : len(row)] = row
    return out


def _pack_strut(model, fa: _Arena, ia: _Arena, hdr: np.ndarray) -> tuple:
    """Append one LFD's floats and integers to the arenas, its header's offsets into ``hdr`` (STRUT slots); returns
    its numbers of heat-law states and of wall temperatures."""
    ch, prim, g = model.chambers, model.primitives, model.gas
    n, m = len(ch), len(model.valves)
    K = max(max(len(c.displacement_area.z), len(c.bearing_area.z)) for c in ch)
    sched = [v.area_schedule() for v in model.valves]
    S = max([1] + [len(s[0]) for s in sched if s is not None])
    dv, dfo = _damper_table(getattr(prim, "damper_tables", ()))
    pic = critical_pressure_ratio(g.kappa)
    strut_floats = {
        "kappa": g.kappa,
        "gas_constant": g.gas_constant,
        "ambient_pressure": model.ambient_pressure,
        "ambient_temperature": model.ambient_temperature,
        "stiffness": prim.stiffness,
        "damping": getattr(prim, "damping", 0.0),
        "critical_ratio": pic,
    }
    valves = np.zeros((m, VP_SIZE))
    for k, v in enumerate(model.valves):
        par = np.asarray(v.parameters(), float)
        valves[k, : len(par)] = par
        valves[k, VP_PSI_LAMINAR] = psi_given_critical(par[VP_LAMINAR_PRESSURE_RATIO], g.kappa, pic)
    d = [c.displacement_area for c in ch]
    b = [c.bearing_area for c in ch]
    hdr[[ST_CHAMBERS, ST_VALVES, ST_MAXWELL, ST_JENKINS, ST_TABLE_STRIDE, ST_SCHEDULE_STRIDE, ST_DAMPER_KNOTS]] = [
        n,
        m,
        len(prim.maxwell),
        len(prim.jenkins),
        K,
        S,
        len(dv),
    ]
    floats = {
        ST_FLOATS: [strut_floats[name] for name in blocks.STRUT_FLOATS.names],
        ST_VOLUME: [c.volume for c in ch],
        ST_WALL_AREA: [c.wall_area for c in ch],
        ST_DISPLACEMENT_Z: _pad_rows([t.z for t in d], K),
        ST_DISPLACEMENT_AREA: _pad_rows([t.value for t in d], K),
        ST_DISPLACEMENT_INTEGRAL: _pad_rows([t.cumulative for t in d], K),
        ST_BEARING_Z: _pad_rows([t.z for t in b], K),
        ST_BEARING_AREA: _pad_rows([t.value for t in b], K),
        ST_VALVE_PARAMETERS: valves,
        ST_SCHEDULE_TIME: _pad_rows([s[0] if s is not None else [] for s in sched], S),
        ST_SCHEDULE_AREA: _pad_rows([s[1] if s is not None else [] for s in sched], S),
        ST_JENKINS_STIFFNESS: [j[0] for j in prim.jenkins],
        ST_JENKINS_SLIP: [j[1] for j in prim.jenkins],
        ST_MAXWELL_STIFFNESS_RATE: [q[0] for q in prim.maxwell],
        ST_MAXWELL_TAU: [q[1] for q in prim.maxwell],
        ST_DAMPER_VELOCITY: dv,
        ST_DAMPER_FORCE: dfo,
    }
    heat = _heat_blocks(model)
    controls = _control_blocks(model)
    floats.update(
        {
            ST_HEAT_PARAMETERS: heat["parameters"],
            ST_HEAT_POLES: heat["poles"],
            ST_HEAT_RESIDUES: heat["residues"],
            ST_CONTROL_PARAMETERS: controls,
            ST_CONTROL_FILTER_COEFFICIENTS: _filter_coefficients(model),
        }
    )
    for slot, values in floats.items():
        hdr[slot] = fa.add(values)
    _pack_level(model, fa, hdr)
    ints = {
        ST_DISPLACEMENT_KNOTS: [len(t.z) for t in d],
        ST_BEARING_KNOTS: [len(t.z) for t in b],
        ST_VALVE_LAW: [v.code for v in model.valves],
        ST_VALVE_FROM: [v.between[0] for v in model.valves],
        ST_VALVE_TO: [v.between[1] for v in model.valves],
        ST_SCHEDULE_KNOTS: [len(s[0]) if s is not None else 0 for s in sched],
        ST_HEAT_LAW: heat["law"],
        ST_HEAT_MODES: heat["modes"],
        ST_HEAT_STATE: heat["state"],
        ST_WALL_STATE: heat["wall"],
        ST_VALVE_CONTROL: _valve_controls(model),
        ST_CONTROL_FILTER_OFFSET: _filter_offsets(model),
    }
    for slot, values in ints.items():
        hdr[slot] = ia.add(values)
    hdr[ST_HEAT_STRIDE] = heat["stride"]
    hdr[ST_CONTROLS] = len(model.controls)
    return heat["n_heat"], heat["n_walls"]


def _pack_level(model, fa: _Arena, hdr: np.ndarray) -> None:
    """The level controller's block (:data:`~airspring.numerics.blocks.LEVEL`) and header entries (none: 0)."""
    lc = model.level_control
    if lc is None:
        return
    block = np.zeros(blocks.LEVEL.size)
    block[[LC_HEIGHT, LC_DEAD_BAND, LC_FILL_RATE, LC_BLEED_RATE, LC_DELAY]] = (
        lc.height,
        lc.dead_band,
        lc.fill_rate,
        lc.bleed_rate,
        lc.delay,
    )
    hdr[ST_LEVEL_PARAMETERS] = fa.add(block)
    hdr[ST_LEVEL], hdr[ST_LEVEL_CHAMBER] = 1, lc.chamber


def _control_blocks(model) -> np.ndarray:
    """Each controller's block (:data:`~airspring.numerics.blocks.CONTROL`)."""
    out = np.zeros((len(model.controls), CT_SIZE))
    for c, ctl in enumerate(model.controls):
        out[c, [CT_ON_AREA, CT_OFF_AREA, CT_TIME_CONSTANT]] = ctl.on_area, ctl.off_area, ctl.time_constant
        out[c, [CT_W_BB, CT_W_BW, CT_W_WW]] = ctl.weights()
        bp = ctl.filter()
        if bp is not None:
            out[c, [CT_SECTIONS, CT_SECTION_GAIN, CT_THRESHOLD, CT_ENVELOPE_TIME]] = (
                len(bp.sections),
                bp.gain,
                bp.threshold,
                bp.envelope_time,
            )
    return out


def _filters(model) -> list:
    """Each controller's band-pass (:class:`~airspring.physics.control.BandPass`), None for one without."""
    return [ctl.filter() for ctl in model.controls]


def _filter_offsets(model) -> list:
    """Per controller the offset of its first filter state from the strut's first (-1: none)."""
    out, at = [], 0
    for bp in _filters(model):
        out.append(at if bp is not None else -1)
        at += bp.states if bp is not None else 0
    return out


def filter_states(model) -> int:
    """Number of filter states of the LFD's controllers (two per band-pass section and an envelope each)."""
    return sum(bp.states for bp in _filters(model) if bp is not None)


def _filter_coefficients(model) -> list:
    """The sections' (a_j, b_j) at the offsets of their states (the envelope's place holds 0)."""
    out = []
    for bp in _filters(model):
        if bp is not None:
            out += [x for ab in bp.sections for x in ab] + [0.0]
    return out


def filter_scales(model) -> list:
    """Typical magnitudes of the filter states (:meth:`~airspring.physics.control.BandPass.scales`)."""
    return [x for bp in _filters(model) if bp is not None for x in bp.scales()]


def _valve_controls(model) -> list:
    """Per valve the index of the controller that drives its area, -1 for none."""
    which = [-1] * len(model.valves)
    for c, ctl in enumerate(model.controls):
        which[ctl.valve] = c
    return which


def _heat_blocks(model) -> dict:
    """Each chamber's heat-transfer block (:data:`~airspring.numerics.blocks.HEAT`), its law's modes and wall state."""
    n = model.n_chambers
    params = np.zeros((n, HT_SIZE))
    laws = [model.heat_law(r) for r in range(n)]
    modes = [law.modes() for law in laws]
    stride = max([1] + [len(p) for p, _ in modes])
    counts = [len(p) for p, _ in modes]
    walls, w = [], 0
    for r, (c, law) in enumerate(zip(model.chambers, laws)):
        block = law.kernel_parameters()
        if c.wall is not None:
            block = {
                **block,
                "wall_capacity": c.wall.heat_capacity,
                "outer_conductance": c.wall.outer_conductance(c.wall_area),
            }
        for key, value in block.items():
            params[r, blocks.HEAT.index(key)] = value
        walls.append(w if c.wall is not None else -1)
        w += c.wall is not None
    return {
        "parameters": params,
        "law": [law.code for law in laws],
        "modes": counts,
        "state": np.concatenate(([0], np.cumsum(counts)[:-1])).astype(int),
        "wall": walls,
        "stride": stride,
        "poles": _pad_rows([p for p, _ in modes], stride),
        "residues": _pad_rows([k for _, k in modes], stride),
        "n_heat": int(sum(counts)),
        "n_walls": w,
    }


def pack_system(models, excitation, mechanics) -> System:
    """Pack struts (:class:`~airspring.model.LFD` s), an excitation and a mechanics block into a :class:`System`.

    ``models``: one LFD per strut of the mechanics, in its strut order. ``excitation`` has
    ``kernel_arrays()`` returning ``(kind, xpar, xt, xz)`` (see :mod:`airspring.excitation`; ``xz``
    holds 4 spline coefficients per knot, track after track), or is None (at rest). ``mechanics``: a
    :class:`~airspring.numerics.mechanics.MechanicsBlock` (:meth:`MechanicsSpec.block
    <airspring.numerics.mechanics.MechanicsSpec.block>`).
    """
    models = tuple(models)
    module = mechanics.spec.module
    if any(getattr(mo, "controls", ()) for mo in models) and not (
        hasattr(module, "velocities") and getattr(module, "measures_velocities", lambda block: True)(mechanics)
    ):
        raise ValueError(
            f"control: the {mechanics.spec.name!r} mechanics measures no body and wheel velocities; "
            "expected a vehicle (a quarter car, or a multibody with strut_body and strut_wheel) for a valve "
            "controller: drop the [control] table to run this LFD on the rig"
        )
    if any(getattr(mo, "level_control", None) is not None for mo in models) and not mechanics.states:
        raise ValueError(
            f"level_control: the {mechanics.spec.name!r} mechanics prescribes the stroke, so it has no body whose "
            "height a level controller could hold; expected a vehicle: drop the [level_control] table to run "
            "this LFD on the rig"
        )
    if len(models) != mechanics.struts:
        raise ValueError(
            f"mechanics {mechanics.spec.name!r} carries {mechanics.struts} strut(s); {len(models)} LFD model(s) given"
        )
    if excitation is None:
        xkind, xpar, xt, xz = HARMONIC, np.zeros(EX_SIZE), np.zeros(1), np.zeros(1)
    else:
        xkind, xpar, xt, xz = excitation.kernel_arrays()
    fa, ia = _Arena(EX_SIZE, float), _Arena(SYS_SIZE, np.int64)
    fa.parts[0][:] = np.asarray(xpar, float)
    sys_hdr = ia.parts[0]
    ns = len(models)
    sys_hdr[SYS_STRUTS], sys_hdr[SYS_MODE] = ns, mechanics.spec.code
    sys_hdr[SYS_MECH_FLOATS] = fa.add(mechanics.floats)
    sys_hdr[SYS_MECH_INTS] = ia.add(mechanics.ints)
    sys_hdr[SYS_EXCITATION_KIND], sys_hdr[SYS_EXCITATION_KNOTS] = xkind, len(xt)
    sys_hdr[SYS_EXCITATION_TRACKS] = max(1, len(xz) // (4 * len(xt)))
    sys_hdr[SYS_EXCITATION_TIMES] = fa.add(xt)
    sys_hdr[SYS_EXCITATION_COEFFICIENTS] = fa.add(xz)
    headers = np.zeros((ns, ST_SIZE), np.int64)
    thermal = [_pack_strut(model, fa, ia, hdr) for hdr, model in zip(headers, models)]
    struts, pos, q0, hpos, opos, sw = [], 0, 0, 0, 0, 0
    sizes = [
        (len(mo.chambers), len(mo.primitives.maxwell), len(mo.primitives.jenkins), len(mo.valves)) for mo in models
    ]
    ncs = [len(mo.controls) for mo in models]
    nfs = [filter_states(mo) for mo in models]
    nls = [int(getattr(mo, "level_control", None) is not None) for mo in models]
    n_dyn = sum(
        2 * n + nq + nh + nw + nc + nf + LS_SIZE * nl
        for (n, nq, _, _), (nh, nw), nc, nf, nl in zip(sizes, thermal, ncs, nfs, nls)
    ) + len(mechanics.states)
    q0 = n_dyn
    for hdr, (n, nq, nj, nv), (nh, nw), nc, nf, nl in zip(headers, sizes, thermal, ncs, nfs, nls):
        end = pos + 2 * n + nq + nh + nw + nc + nf + LS_SIZE * nl
        hdr[ST_MASS], hdr[ST_ENERGY], hdr[ST_MAXWELL_FORCE] = pos, pos + n, pos + 2 * n
        hdr[ST_HEAT_STATES], hdr[ST_WALL_STATES], hdr[ST_STATES_END] = pos + 2 * n + nq, pos + 2 * n + nq + nh, end
        hdr[ST_CONTROL_STATES] = end - LS_SIZE * nl - nf - nc
        hdr[ST_CONTROL_FILTERS] = end - LS_SIZE * nl - nf
        hdr[ST_LEVEL_STATES] = end - LS_SIZE * nl
        hdr[ST_QUADRATURES], hdr[ST_HISTORY], hdr[ST_OUTPUTS], hdr[ST_SWITCHES] = q0, hpos, opos, sw
        struts.append(
            StrutLayout(n, nq, nj, nv, slice(pos, end), q0, slice(hpos, hpos + nj + 1), opos, nh, nw, nc, nf=nf, nl=nl)
        )
        pos, q0, hpos, opos, sw = (
            end,
            q0 + N_QUADRATURES,
            hpos + nj + 1,
            opos + SO_PRESSURE + 3 * n + 2 * nc + len(LEVEL_OUTPUTS) * nl,
            sw + N_SWITCHES * nv,
        )
    sys_hdr[SYS_VALVE_SWITCHES] = sw
    for hdr, (_, _, nj, _) in zip(headers, sizes):
        hdr[ST_FRICTION_SWITCHES] = sw if nj > 0 else -1
        sw += nj + 1 if nj > 0 else 0
    for hdr, nc in zip(headers, ncs):
        hdr[ST_CONTROL_SWITCHES] = sw
        sw += nc
    for hdr, nl in zip(headers, nls):
        hdr[ST_LEVEL_SWITCHES] = sw
        sw += 2 * nl
    sys_hdr[SYS_SWITCHES], sys_hdr[SYS_JENKINS] = sw, sum(nj for _, _, nj, _ in sizes)
    sys_hdr[SYS_MECH_STATES], sys_hdr[SYS_N_DYNAMIC] = pos, n_dyn
    sys_hdr[SYS_MECH_QUADRATURES], sys_hdr[SYS_MECH_OUTPUTS] = q0, opos
    sys_hdr[SYS_STRUT_HEADERS] = ia.add(headers)
    size = q0 + len(mechanics.quadratures)
    return System(KernelParams(fa.array(), ia.array()), models, mechanics, tuple(struts), n_dyn, size)


def pack(model, excitation, mode: int = PRESCRIBED, **mechanics) -> KernelParams:
    """Pack one :class:`~airspring.model.LFD`, an excitation and a fixed mechanics into :class:`KernelParams`.

    ``excitation`` has ``kernel_arrays()`` returning ``(kind, xpar, xt, xz)`` (see
    :mod:`airspring.excitation`): the compression itself (``mode=PRESCRIBED``), the base
    displacement under a carried mass (``mode=MASS_ON_BASE``, keywords ``mass`` [kg] and
    ``weight`` [N]) or the road height under a quarter car (``mode=QUARTER_CAR``, keywords
    ``body_mass``, ``wheel_mass``, ``tire_stiffness``, ``tire_damping``, ``gravity``,
    ``static_compression``). The keywords are the mechanics' ``FLOATS``
    (:mod:`airspring.numerics.mechanics`).
    """
    return pack_system([model], excitation, _mechanics.spec(mode).block(**mechanics)).P


# -- one strut: geometry, gas, valves, bellows elements ---------------------------------------------------------


@compiled(inline="always")
def chamber_volume(f, ip, sh, r, z):
    r""":math:`V_r(z) = V_{r0} - \int_0^z A_r\,d\zeta` [m^3] of chamber ``r`` of the strut at ``sh``."""
    K = ip[sh + ST_TABLE_STRIDE]
    return f[ip[sh + ST_VOLUME] + r] - table_integral(
        f,
        ip[sh + ST_DISPLACEMENT_Z] + r * K,
        ip[sh + ST_DISPLACEMENT_AREA] + r * K,
        ip[sh + ST_DISPLACEMENT_INTEGRAL] + r * K,
        ip[ip[sh + ST_DISPLACEMENT_KNOTS] + r],
        z,
    )


@compiled(inline="always")
def _table(ip, sh, r, zslot, vslot, nslot):
    """Where chamber ``r``'s table of the strut at ``sh`` is: (f index of its knots, of its values, its knot count)."""
    K = ip[sh + ST_TABLE_STRIDE]
    return ip[sh + zslot] + r * K, ip[sh + vslot] + r * K, ip[ip[sh + nslot] + r]


@compiled(inline="always")
def displacement_area(f, ip, sh, r, z):
    """Displacement area :math:`A_r(z) = -dV_r/dz` [m^2] of chamber ``r``."""
    oz, ov, n = _table(ip, sh, r, ST_DISPLACEMENT_Z, ST_DISPLACEMENT_AREA, ST_DISPLACEMENT_KNOTS)
    return table_value(f, oz, ov, n, z)


@compiled(inline="always")
def displacement_slope(f, ip, sh, r, z, s):
    """:math:`dA_r/dz` [m], one-sided in the direction ``s``."""
    oz, ov, n = _table(ip, sh, r, ST_DISPLACEMENT_Z, ST_DISPLACEMENT_AREA, ST_DISPLACEMENT_KNOTS)
    return table_slope(f, oz, ov, n, z, s)


@compiled(inline="always")
def bearing_area(f, ip, sh, r, z):
    """Bearing (force) area :math:`A_{T,r}(z)` [m^2] of chamber ``r``."""
    oz, ov, n = _table(ip, sh, r, ST_BEARING_Z, ST_BEARING_AREA, ST_BEARING_KNOTS)
    return table_value(f, oz, ov, n, z)


@compiled(inline="always")
def bearing_slope(f, ip, sh, r, z, s):
    """:math:`dA_{T,r}/dz` [m], one-sided in the direction ``s``."""
    oz, ov, n = _table(ip, sh, r, ST_BEARING_Z, ST_BEARING_AREA, ST_BEARING_KNOTS)
    return table_slope(f, oz, ov, n, z, s)


@compiled(inline="always")
def chamber_pressure(y, f, ip, sh, r, z):
    """Pressure [Pa] of chamber ``r`` (ideal gas, :math:`p = (\\kappa-1)U/V`)."""
    return pressure_from_energy(
        y[ip[sh + ST_ENERGY] + r], chamber_volume(f, ip, sh, r, z), f[ip[sh + ST_FLOATS] + SF_KAPPA]
    )


@compiled(inline="always")
def chamber_temperature(y, ip, sh, r, cv):
    """Temperature [K] of chamber ``r`` (:math:`T = U/(m c_v)`)."""
    return temperature_from_energy(y[ip[sh + ST_ENERGY] + r], y[ip[sh + ST_MASS] + r], cv)


@compiled(inline="always")
def valve_area(t, y, f, ip, sh, k, code, o):
    """Area [m^2] of valve ``k`` (its parameter block at ``o``): its schedule at ``t`` [s] for a scheduled orifice,
    its area state for a controlled one (:func:`control_rhs`)."""
    c = ip[ip[sh + ST_VALVE_CONTROL] + k]
    if c >= 0:
        return y[ip[sh + ST_CONTROL_STATES] + c]
    ns = ip[ip[sh + ST_SCHEDULE_KNOTS] + k]
    if code == ORIFICE and ns > 0:
        S = ip[sh + ST_SCHEDULE_STRIDE]
        return table_value(f, ip[sh + ST_SCHEDULE_TIME] + k * S, ip[sh + ST_SCHEDULE_AREA] + k * S, ns, t)
    return f[o + VP_AREA]


@compiled(inline="always")
def valve_flow(code, area, f, o, pa_, ta_, pb_, tb_, kappa, R, pic):
    """Mass flow [kg/s] through the valve whose parameter block is at ``f[o:]`` (:func:`~airspring.physics.valves.valve_mass_flow_fast`)."""
    return valve_mass_flow_fast(
        code,
        area,
        f[o + VP_DISCHARGE_COEFFICIENT],
        f[o + VP_LAMINAR_PRESSURE_RATIO],
        f[o + VP_CONDUCTANCE],
        f[o + VP_OPENING_PRESSURE],
        f[o + VP_AREA_RESILIENCE],
        f[o + VP_MAX_AREA],
        f[o + VP_LEAK_AREA],
        pa_,
        ta_,
        pb_,
        tb_,
        kappa,
        R,
        pic,
        f[o + VP_PSI_LAMINAR],
    )


@compiled(inline="always")
def wall_temperature(y, f, ip, sh, r):
    """Wall temperature [K] of chamber ``r``: its state where the wall stores heat, else the ambient."""
    w = ip[ip[sh + ST_WALL_STATE] + r]
    if w < 0:
        return f[ip[sh + ST_FLOATS] + SF_AMBIENT_TEMPERATURE]
    return y[ip[sh + ST_WALL_STATES] + w]


@compiled(inline="always")
def _conduction_scales(y, z, f, ip, sh, r, cp):
    r"""The conduction law's :math:`g = \lambda A_W^2/(c_g^2 V)` [W/K] and :math:`r = g/(m c_p)` [1/s] at the current state."""
    o = ip[sh + ST_HEAT_PARAMETERS] + r * HT_SIZE
    aw = f[ip[sh + ST_WALL_AREA] + r]
    cg = f[o + HT_LENGTH_FACTOR]
    g = f[o + HT_CONDUCTIVITY] * aw * aw / (cg * cg * chamber_volume(f, ip, sh, r, z))
    return g, g / (y[ip[sh + ST_MASS] + r] * cp)


@compiled(inline="always")
def chamber_heat_rhs(y, z, f, ip, sh, r, T, cp, dydt):
    r"""Heat flow [W] into the gas of chamber ``r`` at gas temperature ``T`` [K] (:mod:`airspring.physics.heat`); writes
    the rates of its heat-law states and of its wall temperature where that is a state.

    Constant law :math:`\dot Q = h A_W (T_W - T)`; conduction law
    :math:`\dot Q = g[\hat h_0 e + \sum_j k_j (e - \xi_j)]`, :math:`\dot\xi_j = r\nu_j(e - \xi_j)`,
    :math:`e = T_W - T`; a wall that stores heat :math:`C_W\dot T_W = -\dot Q - h_o A_o (T_W - T_a)`.
    """
    o = ip[sh + ST_HEAT_PARAMETERS] + r * HT_SIZE
    tw = wall_temperature(y, f, ip, sh, r)
    if ip[ip[sh + ST_HEAT_LAW] + r] == CONSTANT:
        q = wall_heat_flow(f[o + HT_COEFFICIENT], f[ip[sh + ST_WALL_AREA] + r], tw, T)
    else:
        g, rate = _conduction_scales(y, z, f, ip, sh, r, cp)
        e = tw - T
        k0 = ip[sh + ST_HEAT_STATES] + ip[ip[sh + ST_HEAT_STATE] + r]
        po = ip[sh + ST_HEAT_POLES] + r * ip[sh + ST_HEAT_STRIDE]
        ro = ip[sh + ST_HEAT_RESIDUES] + r * ip[sh + ST_HEAT_STRIDE]
        acc = f[o + HT_STEADY_NUSSELT] * e
        for j in range(ip[ip[sh + ST_HEAT_MODES] + r]):
            d = e - y[k0 + j]
            acc += f[ro + j] * d
            dydt[k0 + j] = rate * f[po + j] * d
        q = g * acc
    w = ip[ip[sh + ST_WALL_STATE] + r]
    if w >= 0:
        ta = f[ip[sh + ST_FLOATS] + SF_AMBIENT_TEMPERATURE]
        dydt[ip[sh + ST_WALL_STATES] + w] = (-q - f[o + HT_OUTER_CONDUCTANCE] * (tw - ta)) / f[o + HT_WALL_CAPACITY]
    return q


@compiled(inline="always")
def gas_rhs(t, y, z, zdot, f, ip, sh, dydt):
    r"""Mass and energy balance of every chamber of a strut (eqs. (7)-(13)) for given ``z`` [m], ``zdot`` [m/s].

    Writes :math:`\dot m_i`, :math:`\dot U_i` into the strut's rows and the rates of its quadratures
    :math:`W_{pV}`, :math:`Q_{in}`:

    .. math::
        \dot m_i = \sum_{in} \dot m - \sum_{out} \dot m, \qquad
        \dot U_i = p_i A_i \dot z + c_p\Big(\sum_{in}\dot m\,T_{up} - \sum_{out}\dot m\,T_i\Big) + h A_{W,i}(T_a - T_i)

    (:math:`-p_i\,dV_i/dt = p_i A_i \dot z`). Flow through a valve carries the enthalpy of the
    chamber at the higher pressure (eq. (11)). Returns the gas force
    :math:`F_{gas} = \sum_i (p_i - p_a) A_{T,i}(z)` [N] (eq. (17)).
    """
    n, fo = ip[sh + ST_CHAMBERS], ip[sh + ST_FLOATS]
    im, ie = ip[sh + ST_MASS], ip[sh + ST_ENERGY]
    kappa, R, pa = f[fo + SF_KAPPA], f[fo + SF_GAS_CONSTANT], f[fo + SF_AMBIENT_PRESSURE]
    cv = R / (kappa - 1.0)
    cp = kappa * cv
    wpv = 0.0
    qin = 0.0
    force = 0.0
    for r in range(n):
        p = chamber_pressure(y, f, ip, sh, r, z)
        T = chamber_temperature(y, ip, sh, r, cv)
        A = displacement_area(f, ip, sh, r, z)
        dydt[im + r] = 0.0
        work = p * A * zdot
        q = chamber_heat_rhs(y, z, f, ip, sh, r, T, cp, dydt)
        dydt[ie + r] = work + q
        wpv += work
        qin += q
        force += (p - pa) * bearing_area(f, ip, sh, r, z)
    pic = f[fo + SF_CRITICAL_RATIO]
    for k in range(ip[sh + ST_VALVES]):
        a, b = ip[ip[sh + ST_VALVE_FROM] + k], ip[ip[sh + ST_VALVE_TO] + k]
        pa_ = chamber_pressure(y, f, ip, sh, a, z)
        pb_ = chamber_pressure(y, f, ip, sh, b, z)
        ta_ = chamber_temperature(y, ip, sh, a, cv)
        tb_ = chamber_temperature(y, ip, sh, b, cv)
        code = ip[ip[sh + ST_VALVE_LAW] + k]
        o = ip[sh + ST_VALVE_PARAMETERS] + k * VP_SIZE
        md = valve_flow(code, valve_area(t, y, f, ip, sh, k, code, o), f, o, pa_, ta_, pb_, tb_, kappa, R, pic)
        tup = ta_ if md >= 0.0 else tb_
        dydt[im + a] -= md
        dydt[im + b] += md
        dydt[ie + a] -= md * cp * tup
        dydt[ie + b] += md * cp * tup
    iq = ip[sh + ST_QUADRATURES]
    dydt[iq + SQ_W_PV] = wpv
    dydt[iq + SQ_Q_IN] = qin
    return force


@compiled(inline="always")
def _clear_columns(jac, c0, c1):
    for c in range(c0, c1):
        for r in range(jac.shape[0]):
            jac[r, c] = 0.0


@compiled(inline="always")
def _chamber_partials(y, z, zdot, f, ip, sh, jac, gz, gzd, r, s):
    r"""One chamber's partials for :func:`gas_jacobian`: returns its :math:`\partial F_{gas}/\partial z`, force,
    and work partials by z and zdot."""
    n, fo = ip[sh + ST_CHAMBERS], ip[sh + ST_FLOATS]
    im, ie, iq = ip[sh + ST_MASS], ip[sh + ST_ENERGY], ip[sh + ST_QUADRATURES]
    kappa, R, pa = f[fo + SF_KAPPA], f[fo + SF_GAS_CONSTANT], f[fo + SF_AMBIENT_PRESSURE]
    cv = R / (kappa - 1.0)
    V = chamber_volume(f, ip, sh, r, z)
    m, U = y[im + r], y[ie + r]
    T = temperature_from_energy(U, m, cv)
    pU = (kappa - 1.0) / V
    TU = 1.0 / (m * cv)
    Tm = -T / m
    A = displacement_area(f, ip, sh, r, z)
    AT = bearing_area(f, ip, sh, r, z)
    hA = 0.0
    if ip[ip[sh + ST_HEAT_LAW] + r] == CONSTANT:
        hA = f[ip[sh + ST_HEAT_PARAMETERS] + r * HT_SIZE + HT_COEFFICIENT] * f[ip[sh + ST_WALL_AREA] + r]
    jac[ie + r, ie + r] += pU * A * zdot - hA * TU
    jac[ie + r, im + r] += -hA * Tm
    jac[iq + SQ_W_PV, ie + r] += pU * A * zdot
    jac[iq + SQ_Q_IN, ie + r] += -hA * TU
    jac[iq + SQ_Q_IN, im + r] += -hA * Tm
    jac[iq + SQ_W_GAS, ie + r] += pU * AT * zdot
    p = pressure_from_energy(U, V, kappa)
    pz = p * A / V
    Az = displacement_slope(f, ip, sh, r, z, s)
    ATz = bearing_slope(f, ip, sh, r, z, s)
    gz[im + r] = 0.0
    gzd[im + r] = 0.0
    gz[ie + r] = (pz * A + p * Az) * zdot
    gzd[ie + r] = p * A
    return pz * AT + (p - pa) * ATz, (p - pa) * AT, gz[ie + r], p * A


@compiled(inline="always")
def _valve_partials(t, y, z, f, ip, sh, jac, gz, k):
    """One valve's partials for :func:`gas_jacobian`: its flow's by the masses and energies of its two chambers,
    and by z through their pressures."""
    fo = ip[sh + ST_FLOATS]
    im, ie = ip[sh + ST_MASS], ip[sh + ST_ENERGY]
    kappa, R = f[fo + SF_KAPPA], f[fo + SF_GAS_CONSTANT]
    cv = R / (kappa - 1.0)
    cp = kappa * cv
    a, b = ip[ip[sh + ST_VALVE_FROM] + k], ip[ip[sh + ST_VALVE_TO] + k]
    ma, Ua, mb, Ub = y[im + a], y[ie + a], y[im + b], y[ie + b]
    Va, Vb = chamber_volume(f, ip, sh, a, z), chamber_volume(f, ip, sh, b, z)
    pUa = (kappa - 1.0) / Va
    pUb = (kappa - 1.0) / Vb
    pa_, pb_ = pressure_from_energy(Ua, Va, kappa), pressure_from_energy(Ub, Vb, kappa)
    ta_ = temperature_from_energy(Ua, ma, cv)
    tb_ = temperature_from_energy(Ub, mb, cv)
    code = ip[ip[sh + ST_VALVE_LAW] + k]
    o = ip[sh + ST_VALVE_PARAMETERS] + k * VP_SIZE
    md, d_pa, d_ta, d_pb, d_tb = valve_mass_flow_partials(
        code,
        valve_area(t, y, f, ip, sh, k, code, o),
        f[o + VP_DISCHARGE_COEFFICIENT],
        f[o + VP_LAMINAR_PRESSURE_RATIO],
        f[o + VP_CONDUCTANCE],
        f[o + VP_OPENING_PRESSURE],
        f[o + VP_AREA_RESILIENCE],
        f[o + VP_MAX_AREA],
        f[o + VP_LEAK_AREA],
        pa_,
        ta_,
        pb_,
        tb_,
        kappa,
        R,
        f[fo + SF_CRITICAL_RATIO],
        f[o + VP_PSI_LAMINAR],
    )
    TUa, Tma = 1.0 / (ma * cv), -ta_ / ma
    TUb, Tmb = 1.0 / (mb * cv), -tb_ / mb
    # d mdot / d [m_a, U_a, m_b, U_b]
    g_ma, g_Ua = d_ta * Tma, d_pa * pUa + d_ta * TUa
    g_mb, g_Ub = d_tb * Tmb, d_pb * pUb + d_tb * TUb
    up_a = md >= 0.0
    tup = ta_ if up_a else tb_
    cols = (im + a, ie + a, im + b, ie + b)
    gs = (g_ma, g_Ua, g_mb, g_Ub)
    # d T_up / d [m_a, U_a, m_b, U_b]
    dts = (Tma, TUa, 0.0, 0.0) if up_a else (0.0, 0.0, Tmb, TUb)
    for q in range(4):
        c = cols[q]
        dm = gs[q]
        de = cp * (tup * dm + md * dts[q])
        jac[im + a, c] -= dm
        jac[im + b, c] += dm
        jac[ie + a, c] -= de
        jac[ie + b, c] += de
    # d mdot / dz through the pressures (the temperatures do not depend on z)
    Aa = displacement_area(f, ip, sh, a, z)
    Ab = displacement_area(f, ip, sh, b, z)
    dmz = d_pa * pa_ * Aa / Va + d_pb * pb_ * Ab / Vb
    gz[im + a] -= dmz
    gz[im + b] += dmz
    gz[ie + a] -= cp * tup * dmz
    gz[ie + b] += cp * tup * dmz
    c = ip[ip[sh + ST_VALVE_CONTROL] + k]
    if c >= 0:
        # the orifice law is proportional to its area: d mdot/dA = mdot(A = 1)
        ca = ip[sh + ST_CONTROL_STATES] + c
        g = valve_flow(code, 1.0, f, o, pa_, ta_, pb_, tb_, kappa, R, f[fo + SF_CRITICAL_RATIO])
        jac[im + a, ca] -= g
        jac[im + b, ca] += g
        jac[ie + a, ca] -= g * cp * tup
        jac[ie + b, ca] += g * cp * tup


@compiled(inline="always")
def _heat_partials(y, z, f, ip, sh, jac, gz, r, cp, cv):
    r"""Chamber ``r``'s heat-law and wall partials for :func:`gas_jacobian` (those of the constant law by the
    gas state are in :func:`_chamber_partials`): the energy and ``Q_in`` rows by the law's states, the wall
    temperature and z; the rows of the law's states and of the wall. Returns the heat flow's :math:`\partial/\partial z`."""
    im, ie, iq = ip[sh + ST_MASS], ip[sh + ST_ENERGY], ip[sh + ST_QUADRATURES]
    o = ip[sh + ST_HEAT_PARAMETERS] + r * HT_SIZE
    w = ip[ip[sh + ST_WALL_STATE] + r]
    iw = ip[sh + ST_WALL_STATES] + w
    m, U = y[im + r], y[ie + r]
    T = temperature_from_energy(U, m, cv)
    TU, Tm = 1.0 / (m * cv), -T / m
    qz = 0.0
    if ip[ip[sh + ST_HEAT_LAW] + r] == CONSTANT:
        q_tw = f[o + HT_COEFFICIENT] * f[ip[sh + ST_WALL_AREA] + r]
        q_u, q_m = -q_tw * TU, -q_tw * Tm
    else:
        g, rate = _conduction_scales(y, z, f, ip, sh, r, cp)
        V = chamber_volume(f, ip, sh, r, z)
        A = displacement_area(f, ip, sh, r, z)
        e = wall_temperature(y, f, ip, sh, r) - T
        k0 = ip[sh + ST_HEAT_STATES] + ip[ip[sh + ST_HEAT_STATE] + r]
        po = ip[sh + ST_HEAT_POLES] + r * ip[sh + ST_HEAT_STRIDE]
        ro = ip[sh + ST_HEAT_RESIDUES] + r * ip[sh + ST_HEAT_STRIDE]
        total = f[o + HT_STEADY_NUSSELT]
        acc = total * e
        for j in range(ip[ip[sh + ST_HEAT_MODES] + r]):
            k, nu = f[ro + j], f[po + j]
            d = e - y[k0 + j]
            acc += k * d
            total += k
            rate_j = rate * nu
            jac[ie + r, k0 + j] = -g * k
            jac[iq + SQ_Q_IN, k0 + j] = -g * k
            jac[k0 + j, k0 + j] = -rate_j
            jac[k0 + j, ie + r] = -rate_j * TU
            jac[k0 + j, im + r] = -rate_j * Tm - rate_j * d / m
            if w >= 0:
                jac[k0 + j, iw] = rate_j
            gz[k0 + j] = rate_j * d * A / V
        q_tw = g * total
        q_u, q_m = -q_tw * TU, -q_tw * Tm
        jac[ie + r, ie + r] += q_u
        jac[ie + r, im + r] += q_m
        jac[iq + SQ_Q_IN, ie + r] += q_u
        jac[iq + SQ_Q_IN, im + r] += q_m
        qz = g * acc * A / V
        gz[ie + r] += qz
    if w >= 0:
        cw = f[o + HT_WALL_CAPACITY]
        jac[ie + r, iw] = q_tw
        jac[iq + SQ_Q_IN, iw] = q_tw
        jac[iw, iw] = -(q_tw + f[o + HT_OUTER_CONDUCTANCE]) / cw
        jac[iw, ie + r] = -q_u / cw
        jac[iw, im + r] = -q_m / cw
        if ip[ip[sh + ST_HEAT_LAW] + r] != CONSTANT:
            k0 = ip[sh + ST_HEAT_STATES] + ip[ip[sh + ST_HEAT_STATE] + r]
            for j in range(ip[ip[sh + ST_HEAT_MODES] + r]):
                jac[iw, k0 + j] = -jac[ie + r, k0 + j] / cw
        gz[iw] = -qz / cw
    return qz


@compiled(kernel=True)
def gas_jacobian(t, y, z, zdot, f, ip, sh, jac, gz, gzd):
    r"""Analytic partials of :func:`gas_rhs` (and of the gas-force quadrature) by the masses, the energies, z and zdot.

    Fills the strut's mass and energy columns of ``jac`` (rows: masses, energies, quadratures ``W_pV``,
    ``Q_in``, ``W_gas``), with :math:`\partial p/\partial U = (\kappa-1)/V`,
    :math:`\partial T/\partial U = 1/(m c_v)`, :math:`\partial T/\partial m = -T/m` and the valve
    partials of :func:`~airspring.physics.valves.valve_mass_flow_partials`; and the same rows of
    ``gz`` and ``gzd`` with the partials by the compression and its rate (the rest of them is
    left as it is): :math:`\partial p/\partial z = pA/V` (:math:`dV/dz = -A`), the area tables'
    slopes (one-sided in the direction of :math:`\dot z`), the work :math:`pA\dot z` and the
    force's work :math:`F_{gas}\dot z`; a controlled valve's flow by its area state (the orifice law is
    proportional to its area) and the area's lag :math:`-1/\tau` (its command is piecewise constant).
    Returns :math:`\partial F_{gas}/\partial z` [N/m].
    Checked against finite differences in ``tests/test_jacobian.py``.
    """
    n, iq = ip[sh + ST_CHAMBERS], ip[sh + ST_QUADRATURES]
    s = 1.0 if zdot >= 0.0 else -1.0
    _clear_columns(jac, ip[sh + ST_MASS], ip[sh + ST_MASS] + 2 * n)
    _clear_columns(jac, ip[sh + ST_HEAT_STATES], ip[sh + ST_STATES_END])
    fz = 0.0
    force = 0.0
    wz = 0.0
    wzd = 0.0
    for r in range(n):
        dfz, dforce, dwz, dwzd = _chamber_partials(y, z, zdot, f, ip, sh, jac, gz, gzd, r, s)
        wz += dwz
        wzd += dwzd
        fz += dfz
        force += dforce
    qz = 0.0
    if ip[sh + ST_CONTROL_STATES] > ip[sh + ST_HEAT_STATES]:
        fo = ip[sh + ST_FLOATS]
        cv = f[fo + SF_GAS_CONSTANT] / (f[fo + SF_KAPPA] - 1.0)
        for r in range(n):
            qz += _heat_partials(y, z, f, ip, sh, jac, gz, r, f[fo + SF_KAPPA] * cv, cv)
    for k in range(ip[sh + ST_VALVES]):
        _valve_partials(t, y, z, f, ip, sh, jac, gz, k)
    i0 = ip[sh + ST_CONTROL_STATES]
    for c in range(ip[sh + ST_CONTROLS]):
        jac[i0 + c, i0 + c] = -1.0 / f[ip[sh + ST_CONTROL_PARAMETERS] + c * CT_SIZE + CT_TIME_CONSTANT]
    level_partials(y, f, ip, sh, jac, gz)
    control_filter_partials(y, f, ip, sh, jac, gzd)
    gz[iq + SQ_W_PV], gzd[iq + SQ_W_PV] = wz, wzd
    gz[iq + SQ_Q_IN], gzd[iq + SQ_Q_IN] = qz, 0.0
    gz[iq + SQ_W_GAS], gzd[iq + SQ_W_GAS] = fz * zdot, force
    return fz


@compiled(inline="always")
def schedule_rate(t, y, z, f, ip, sh, fx):
    r"""Adds to ``fx`` the explicit time rate of the strut's valves that follow an area schedule.

    The orifice law is proportional to its area, :math:`\dot m = A(t)\,g(p, T)`, so
    :math:`\partial\dot m/\partial t = g\,dA/dt` (the schedule's slope, forward in time; :math:`g`
    the flow per unit area), carrying the enthalpy of the upstream chamber as in :func:`gas_rhs`.
    """
    fo, S = ip[sh + ST_FLOATS], ip[sh + ST_SCHEDULE_STRIDE]
    im, ie = ip[sh + ST_MASS], ip[sh + ST_ENERGY]
    kappa, R = f[fo + SF_KAPPA], f[fo + SF_GAS_CONSTANT]
    cp = kappa * R / (kappa - 1.0)
    cv = R / (kappa - 1.0)
    for k in range(ip[sh + ST_VALVES]):
        ns = ip[ip[sh + ST_SCHEDULE_KNOTS] + k]
        code = ip[ip[sh + ST_VALVE_LAW] + k]
        if code != ORIFICE or ns == 0:
            continue
        rate = table_slope(f, ip[sh + ST_SCHEDULE_TIME] + k * S, ip[sh + ST_SCHEDULE_AREA] + k * S, ns, t, 1.0)
        if rate == 0.0:
            continue
        a, b = ip[ip[sh + ST_VALVE_FROM] + k], ip[ip[sh + ST_VALVE_TO] + k]
        pa_ = chamber_pressure(y, f, ip, sh, a, z)
        pb_ = chamber_pressure(y, f, ip, sh, b, z)
        ta_ = chamber_temperature(y, ip, sh, a, cv)
        tb_ = chamber_temperature(y, ip, sh, b, cv)
        o = ip[sh + ST_VALVE_PARAMETERS] + k * VP_SIZE
        g = valve_flow(code, 1.0, f, o, pa_, ta_, pb_, tb_, kappa, R, f[fo + SF_CRITICAL_RATIO])
        dm = g * rate
        tup = ta_ if g >= 0.0 else tb_
        fx[im + a] -= dm
        fx[im + b] += dm
        fx[ie + a] -= dm * cp * tup
        fx[ie + b] += dm * cp * tup


@compiled(inline="always")
def elements_partials(y, z, zdot, f, ip, sh, hist, gz, gzd):
    r"""Partials of the strut's bellows elements by z and zdot: its Maxwell rows and ``W_el`` of ``gz``, ``gzd``.

    :math:`\dot q_k = c_k\dot z - q_k/\tau_k`, :math:`F_{el} = kz + c\dot z + F_d(\dot z) + \sum f_k + \sum q_k`
    with the Jenkins tangent stiffnesses (:func:`~airspring.physics.elements.jenkins_stiffness`,
    in the direction of :math:`\dot z`), and :math:`\dot W_{el} = F_{el}\dot z`. Returns
    :math:`(\partial F_{el}/\partial z, \partial F_{el}/\partial\dot z)` [N/m], [N s/m].
    """
    s = 1.0 if zdot >= 0.0 else -1.0
    fo = ip[sh + ST_FLOATS]
    fz, fzd = f[fo + SF_STIFFNESS], f[fo + SF_DAMPING]
    nd = ip[sh + ST_DAMPER_KNOTS]
    if nd > 0:
        fzd += table_slope(f, ip[sh + ST_DAMPER_VELOCITY], ip[sh + ST_DAMPER_FORCE], nd, zdot, 1.0)
    nj, ok, of, oh = ip[sh + ST_JENKINS], ip[sh + ST_JENKINS_STIFFNESS], ip[sh + ST_JENKINS_SLIP], ip[sh + ST_HISTORY]
    z0 = hist[oh + nj]
    for k in range(nj):
        fz += jenkins_stiffness(hist[oh + k], z0, z, f[ok + k], f[of + k], s)
    q0 = ip[sh + ST_MAXWELL_FORCE]
    oc = ip[sh + ST_MAXWELL_STIFFNESS_RATE]
    for k in range(ip[sh + ST_MAXWELL]):
        gz[q0 + k] = 0.0
        gzd[q0 + k] = f[oc + k]
    iq = ip[sh + ST_QUADRATURES]
    fe = element_force(y, z, zdot, f, ip, sh, hist)
    gz[iq + SQ_W_ELEMENTS] = fz * zdot
    gzd[iq + SQ_W_ELEMENTS] = fe + fzd * zdot
    return fz, fzd


@compiled(inline="always")
def gas_force(y, z, f, ip, sh):
    r"""Gas force :math:`F_{gas} = \sum_i (p_i - p_a) A_{T,i}(z)` [N] of a strut (eq. (17)); positive pushes back."""
    pa = f[ip[sh + ST_FLOATS] + SF_AMBIENT_PRESSURE]
    force = 0.0
    for r in range(ip[sh + ST_CHAMBERS]):
        p = chamber_pressure(y, f, ip, sh, r, z)
        force += (p - pa) * bearing_area(f, ip, sh, r, z)
    return force


@compiled(inline="always")
def element_force(y, z, zdot, f, ip, sh, hist):
    r"""Force of a strut's bellows elements [N]: linear spring and damper, damper table, Jenkins elements (from ``hist``), Maxwell branches.

    .. math:: F_{el} = k z + c\dot z + F_d(\dot z) + \sum_k f_k + \sum_k q_k
    """
    fo = ip[sh + ST_FLOATS]
    force = f[fo + SF_STIFFNESS] * z + f[fo + SF_DAMPING] * zdot
    nd = ip[sh + ST_DAMPER_KNOTS]
    if nd > 0:
        force += table_value(f, ip[sh + ST_DAMPER_VELOCITY], ip[sh + ST_DAMPER_FORCE], nd, zdot)
    nj, ok, of, oh = ip[sh + ST_JENKINS], ip[sh + ST_JENKINS_STIFFNESS], ip[sh + ST_JENKINS_SLIP], ip[sh + ST_HISTORY]
    z0 = hist[oh + nj]
    for k in range(nj):
        force += jenkins_force(hist[oh + k], z0, z, f[ok + k], f[of + k])
    q0 = ip[sh + ST_MAXWELL_FORCE]
    for k in range(ip[sh + ST_MAXWELL]):
        force += y[q0 + k]
    return force


@compiled(inline="always")
def elements_rhs(y, zdot, f, ip, sh, dydt):
    r"""Maxwell branches :math:`\dot q_k = c_k \dot z - q_k/\tau_k` into the strut's Maxwell rows."""
    q0 = ip[sh + ST_MAXWELL_FORCE]
    oc, ot = ip[sh + ST_MAXWELL_STIFFNESS_RATE], ip[sh + ST_MAXWELL_TAU]
    for k in range(ip[sh + ST_MAXWELL]):
        dydt[q0 + k] = f[oc + k] * zdot - y[q0 + k] / f[ot + k]


@compiled(inline="always")
def update_strut_jenkins(z, f, ip, sh, hist):
    """Exact update of a strut's Jenkins histories to the compression ``z`` [m] (end of an accepted step)."""
    nj, ok, of, oh = ip[sh + ST_JENKINS], ip[sh + ST_JENKINS_STIFFNESS], ip[sh + ST_JENKINS_SLIP], ip[sh + ST_HISTORY]
    z0 = hist[oh + nj]
    for k in range(nj):
        hist[oh + k] = jenkins_force(hist[oh + k], z0, z, f[ok + k], f[of + k])
    hist[oh + nj] = z


@compiled(kernel=True)
def update_jenkins(z, f, ip, hist):
    """Exact update of the first strut's Jenkins histories to the compression ``z`` [m]."""
    update_strut_jenkins(z, f, ip, strut_header(ip, 0), hist)


@compiled(inline="always")
def control_signal(s, c, t, y, f, ip, sh):
    r"""Switching signal :math:`w_{bb} v_b^2 + w_{bw} v_b v_w + w_{ww} v_w^2` [m^2/s^2] of controller ``c`` of strut ``s``
    (:mod:`airspring.physics.control`), from the body and wheel velocities the mechanics measures."""
    vb, vw = mech.velocities(s, t, y, f, ip)
    o = ip[sh + ST_CONTROL_PARAMETERS] + c * CT_SIZE
    g = f[o + CT_W_BB] * vb * vb + f[o + CT_W_BW] * vb * vw + f[o + CT_W_WW] * vw * vw
    ns = int(f[o + CT_SECTIONS])
    if ns > 0:
        e = ip[sh + ST_CONTROL_FILTERS] + ip[ip[sh + ST_CONTROL_FILTER_OFFSET] + c] + 2 * ns
        g += 2.0 * y[e] - f[o + CT_THRESHOLD] * f[o + CT_THRESHOLD]
    return g


@compiled(inline="always")
def _control_filter(f, ip, sh, c):
    """Where controller ``c``'s band-pass is: (its block in ``f``, its sections (0: none), its first state in y,
    its first section coefficient in ``f``, the sections' gain)."""
    o = ip[sh + ST_CONTROL_PARAMETERS] + c * CT_SIZE
    ns = int(f[o + CT_SECTIONS])
    off = ip[ip[sh + ST_CONTROL_FILTER_OFFSET] + c]
    i0 = ip[sh + ST_CONTROL_FILTERS] + off
    return o, ns, i0, ip[sh + ST_CONTROL_FILTER_COEFFICIENTS] + off, f[o + CT_SECTION_GAIN]


@compiled(inline="always")
def control_filter_rhs(zdot, y, f, ip, sh, dydt):
    r"""A frequency-selective controller's band-pass of the stroke rate ``zdot`` [m/s] and its envelope
    (:class:`~airspring.physics.control.BandPass`): per section :math:`\dot w_1 = w_2`,
    :math:`\dot w_2 = g u - a_j w_2 - b_j w_1` (``u`` the previous section's :math:`w_2`, the first's
    :math:`\dot z`), then :math:`\dot e = (w_2^2 - e)/\tau_e`."""
    for c in range(ip[sh + ST_CONTROLS]):
        o, ns, i0, k0, g = _control_filter(f, ip, sh, c)
        if ns == 0:
            continue
        u = zdot
        for j in range(ns):
            w1, w2 = y[i0 + 2 * j], y[i0 + 2 * j + 1]
            dydt[i0 + 2 * j] = w2
            dydt[i0 + 2 * j + 1] = g * u - f[k0 + 2 * j] * w2 - f[k0 + 2 * j + 1] * w1
            u = w2
        dydt[i0 + 2 * ns] = (u * u - y[i0 + 2 * ns]) / f[o + CT_ENVELOPE_TIME]


@compiled(inline="always")
def control_filter_partials(y, f, ip, sh, jac, gzd):
    """The filter states' columns of :func:`control_filter_rhs` into ``jac`` (the columns cleared before) and
    their partials by the stroke rate into ``gzd`` (the first section's input)."""
    for c in range(ip[sh + ST_CONTROLS]):
        o, ns, i0, k0, g = _control_filter(f, ip, sh, c)
        if ns == 0:
            continue
        gzd[i0 + 1] = g
        for j in range(ns):
            r = i0 + 2 * j
            jac[r, r + 1] = 1.0
            jac[r + 1, r] = -f[k0 + 2 * j + 1]
            jac[r + 1, r + 1] = -f[k0 + 2 * j]
            if j > 0:
                jac[r + 1, r - 1] = g
        e = i0 + 2 * ns
        tau = f[o + CT_ENVELOPE_TIME]
        jac[e, e - 1] = 2.0 * y[e - 1] / tau
        jac[e, e] = -1.0 / tau


@compiled(inline="always")
def control_rhs(s, t, y, f, ip, sh, dydt):
    r"""The controlled valves' areas: :math:`\dot A = (A_{cmd} - A)/\tau`, :math:`A_{cmd} = A_{on}` while the signal
    (:func:`control_signal`) is positive, else :math:`A_{off}`."""
    i0 = ip[sh + ST_CONTROL_STATES]
    for c in range(ip[sh + ST_CONTROLS]):
        o = ip[sh + ST_CONTROL_PARAMETERS] + c * CT_SIZE
        cmd = f[o + CT_ON_AREA] if control_signal(s, c, t, y, f, ip, sh) > 0.0 else f[o + CT_OFF_AREA]
        dydt[i0 + c] = (cmd - y[i0 + c]) / f[o + CT_TIME_CONSTANT]


@compiled(inline="always")
def level_switches(y, f, ip, sh):
    r"""The level controller's switching functions [m]: :math:`h_t - b - h_f` (it fills while positive) and
    :math:`h_f - h_t - b` (it bleeds while positive)."""
    o = ip[sh + ST_LEVEL_PARAMETERS]
    e = y[ip[sh + ST_LEVEL_STATES] + LS_HEIGHT]
    return (f[o + LC_HEIGHT] - f[o + LC_DEAD_BAND]) - e, e - (f[o + LC_HEIGHT] + f[o + LC_DEAD_BAND])


@compiled(inline="always")
def level_flows(y, f, ip, sh):
    """The commanded fill and bleed mass flows [kg/s] of the strut's level controller (:func:`level_switches`)."""
    o = ip[sh + ST_LEVEL_PARAMETERS]
    g_fill, g_bleed = level_switches(y, f, ip, sh)
    return (f[o + LC_FILL_RATE] if g_fill > 0.0 else 0.0), (f[o + LC_BLEED_RATE] if g_bleed > 0.0 else 0.0)


@compiled(inline="always")
def level_rhs(y, z, f, ip, sh, dydt):
    r"""The level controller (:mod:`airspring.physics.level`), after :func:`gas_rhs`: its chamber's mass and energy gain
    :math:`\dot m_{fill} - \dot m_{bleed}` and :math:`c_p(\dot m_{fill} T_a - \dot m_{bleed} T_i)`; the filtered height
    :math:`\dot h_f = (-z - h_f)/\tau`; the air mass and the enthalpy fed integrate the same flows."""
    if ip[sh + ST_LEVEL] == 0:
        return
    fo, o, r = ip[sh + ST_FLOATS], ip[sh + ST_LEVEL_PARAMETERS], ip[sh + ST_LEVEL_CHAMBER]
    cv = f[fo + SF_GAS_CONSTANT] / (f[fo + SF_KAPPA] - 1.0)
    fill, bleed = level_flows(y, f, ip, sh)
    h = f[fo + SF_KAPPA] * cv * (fill * f[fo + SF_AMBIENT_TEMPERATURE] - bleed * chamber_temperature(y, ip, sh, r, cv))
    dydt[ip[sh + ST_MASS] + r] += fill - bleed
    dydt[ip[sh + ST_ENERGY] + r] += h
    i0 = ip[sh + ST_LEVEL_STATES]
    dydt[i0 + LS_HEIGHT] = (-z - y[i0 + LS_HEIGHT]) / f[o + LC_DELAY]
    dydt[i0 + LS_AIR_FED] = fill - bleed
    dydt[i0 + LS_ENTHALPY_FED] = h


@compiled(inline="always")
def level_partials(y, f, ip, sh, jac, gz):
    r"""The level controller's partials for :func:`gas_jacobian`: the bled enthalpy
    :math:`-\dot m_{bleed} c_p T_i` by :math:`U_i` (:math:`-\dot m_{bleed}\kappa/m_i`) and :math:`m_i`
    (:math:`\dot m_{bleed} c_p T_i/m_i`), in the chamber's energy row and the enthalpy fed; the lag's
    :math:`-1/\tau` by :math:`h_f` and by :math:`z`. The flows are piecewise constant (switched)."""
    if ip[sh + ST_LEVEL] == 0:
        return
    fo, o, r = ip[sh + ST_FLOATS], ip[sh + ST_LEVEL_PARAMETERS], ip[sh + ST_LEVEL_CHAMBER]
    kappa = f[fo + SF_KAPPA]
    cv = f[fo + SF_GAS_CONSTANT] / (kappa - 1.0)
    im, ie, i0 = ip[sh + ST_MASS] + r, ip[sh + ST_ENERGY] + r, ip[sh + ST_LEVEL_STATES]
    _, bleed = level_flows(y, f, ip, sh)
    du = -bleed * kappa / y[im]
    dm = bleed * kappa * cv * chamber_temperature(y, ip, sh, r, cv) / y[im]
    jac[ie, ie] += du
    jac[ie, im] += dm
    jac[i0 + LS_ENTHALPY_FED, ie] += du
    jac[i0 + LS_ENTHALPY_FED, im] += dm
    jac[i0 + LS_HEIGHT, i0 + LS_HEIGHT] = -1.0 / f[o + LC_DELAY]
    gz[i0 + LS_HEIGHT] = -1.0 / f[o + LC_DELAY]


# -- the system: every strut on the mechanics ---------------------------------------------------------------------


@compiled(inline="always")
def compression(s, t, y, f, ip):
    """Compression ``z`` [m] of strut ``s`` and its rate [m/s] from the mechanics (:mod:`airspring.numerics.mechanics`)."""
    return mech.compression(s, t, y, f, ip)


@compiled(kernel=True)
def system_rhs(t, y, P, hist, dydt):
    r"""Right-hand side of the system (state layout in the module docstring and :meth:`System.layout`).

    The mechanics (:mod:`airspring.numerics.mechanics`) gives each strut's compression and moves by the
    struts' forces :math:`F_s = F_{gas,s} + F_{el,s}`; e.g. mass on base: :math:`\dot x = v`,
    :math:`M \dot v = F - W`.
    """
    f, ip = P.f, P.i
    mech.rhs(t, y, f, ip, dydt)
    for s in range(ip[SYS_STRUTS]):
        sh = strut_header(ip, s)
        z, zdot = mech.compression(s, t, y, f, ip)
        fg = gas_rhs(t, y, z, zdot, f, ip, sh, dydt)
        elements_rhs(y, zdot, f, ip, sh, dydt)
        fe = element_force(y, z, zdot, f, ip, sh, hist)
        mech.add_force(s, fg + fe, f, ip, dydt)
        iq = ip[sh + ST_QUADRATURES]
        dydt[iq + SQ_W_GAS] = fg * zdot
        dydt[iq + SQ_W_ELEMENTS] = fe * zdot
        control_rhs(s, t, y, f, ip, sh, dydt)
        level_rhs(y, z, f, ip, sh, dydt)
        control_filter_rhs(zdot, y, f, ip, sh, dydt)
    mech.finish(t, y, f, ip, dydt)


@compiled(kernel=True)
def jacobian_signs(t, y, P, signs):
    r"""Directions of the finite-difference perturbations for the Jacobian; returns the one of time.

    A Jenkins element that slips has no tangent stiffness in the direction of motion but its
    full stiffness against it; the Jacobian (and :math:`\partial f/\partial t`) must see the
    former. So every perturbation of a mechanical state is made in the direction that moves the
    compression the way it is moving (the mechanics' ``signs``; for the carried mass,
    ``z = u - x``, the position by ``-sign(zdot)`` and time by ``sign(udot zdot)``). Gas and
    Maxwell states do not enter a Jenkins force: ``+1``.
    """
    for k in range(len(signs)):
        signs[k] = 1.0
    return mech.signs(t, y, P.f, P.i, signs)


@compiled(kernel=True)
def fd_jacobian_columns(t, y, P, hist, f0, jac, ytmp, ftmp, atol, rtol, signs, c0, c1):
    """Forward-difference columns ``c0..c1-1`` of the Jacobian of :func:`system_rhs` (perturbation directions from :func:`jacobian_signs`)."""
    n = len(y)
    for j in range(c0, c1):
        d = signs[j] * 1.5e-8 * max(abs(y[j]), atol[j] / rtol)
        for k in range(n):
            ytmp[k] = y[k]
        ytmp[j] += d
        system_rhs(t, ytmp, P, hist, ftmp)
        for i in range(n):
            jac[i, j] = (ftmp[i] - f0[i]) / d
    return c1 - c0


@compiled(inline="always")
def _strut_rows(gz, gzd, jac, c, a, b, ip, sh):
    """Column ``c`` of the strut's rows (its states and quadratures) by the chain rule: ``a gz + b gzd``."""
    r0 = ip[sh + ST_MASS]
    r1 = ip[sh + ST_STATES_END]
    for r in range(r0, r1):
        jac[r, c] = a * gz[r] + b * gzd[r]
    iq = ip[sh + ST_QUADRATURES]
    for r in range(iq, iq + SQ_W_ELEMENTS + 1):
        jac[r, c] = a * gz[r] + b * gzd[r]


@compiled(inline="always")
def _strut_jacobian(s, t, y, P, hist, jac, gz, gzd):
    r"""Strut ``s``'s own columns (gas, Maxwell) and its partials by z and zdot into ``gz``, ``gzd``; how its force
    enters the mechanics' rows. Returns (:math:`\partial F_s/\partial z`, :math:`\partial F_s/\partial\dot z`)."""
    f, ip = P.f, P.i
    sh = strut_header(ip, s)
    z, zdot = mech.compression(s, t, y, f, ip)
    fz = gas_jacobian(t, y, z, zdot, f, ip, sh, jac, gz, gzd)
    ez, ezd = elements_partials(y, z, zdot, f, ip, sh, hist, gz, gzd)
    fz += ez
    iq, q0, ie = ip[sh + ST_QUADRATURES], ip[sh + ST_MAXWELL_FORCE], ip[sh + ST_ENERGY]
    ot = ip[sh + ST_MAXWELL_TAU]
    for k in range(ip[sh + ST_MAXWELL]):
        c = q0 + k
        for r in range(jac.shape[0]):
            jac[r, c] = 0.0
        jac[c, c] = -1.0 / f[ot + k]
        jac[iq + SQ_W_ELEMENTS, c] = zdot
    if ip[SYS_MECH_STATES] == ip[SYS_N_DYNAMIC]:  # no mechanical states
        return fz, ezd
    kappa = f[ip[sh + ST_FLOATS] + SF_KAPPA]
    for r in range(ip[sh + ST_CHAMBERS]):
        AT = bearing_area(f, ip, sh, r, z)
        mech.force_partial(s, ie + r, (kappa - 1.0) / chamber_volume(f, ip, sh, r, z) * AT, f, ip, jac)
    for k in range(ip[sh + ST_MAXWELL]):
        mech.force_partial(s, q0 + k, 1.0, f, ip, jac)
    return fz, ezd


@compiled(inline="always")
def _state_jacobian(t, y, P, hist, f0, jac, fx, gz, gzd, atol, rtol, signs, with_time):
    r"""The columns of :func:`system_jacobian` (and, ``with_time``, the analytic :math:`\partial f/\partial t` into
    ``fx``); returns the right-hand sides used.

    Leaves :math:`\partial f/\partial z_s` and :math:`\partial f/\partial\dot z_s` of each strut's rows in
    ``gz`` and ``gzd`` (zero elsewhere) unless the mechanics' columns are differenced (they are
    its work arrays then).
    """
    f, ip = P.f, P.i
    im, nd = ip[SYS_MECH_STATES], ip[SYS_N_DYNAMIC]
    for r in range(len(y)):
        gz[r] = 0.0
        gzd[r] = 0.0
        if with_time:
            fx[r] = 0.0
    analytic = mech.analytic(ip)
    if analytic:
        _clear_columns(jac, im, nd)
    for s in range(ip[SYS_STRUTS]):
        fz, ezd = _strut_jacobian(s, t, y, P, hist, jac, gz, gzd)
        if not analytic or im == nd:
            if with_time:
                _strut_time_partial(s, t, y, P, fx, gz, gzd, fz, ezd)
            continue
        sh = strut_header(ip, s)
        for c in range(im, nd):
            a, b = mech.compression_gradient(s, c - im, t, y, f, ip)
            if a == 0.0 and b == 0.0:
                continue
            _strut_rows(gz, gzd, jac, c, a, b, ip, sh)
            mech.force_partial(s, c, a * fz + b * ezd, f, ip, jac)
        if with_time:
            _strut_time_partial(s, t, y, P, fx, gz, gzd, fz, ezd)
    if im == nd:
        return 0
    if not analytic:
        jacobian_signs(t, y, P, signs)
        return fd_jacobian_columns(t, y, P, hist, f0, jac, gz, gzd, atol, rtol, signs, im, nd)
    mech.own_jacobian(t, y, f, ip, jac)
    return 0


@compiled(inline="always")
def _strut_time_partial(s, t, y, P, fx, gz, gzd, fz, ezd):
    """Strut ``s``'s part of the analytic :math:`\\partial f/\\partial t`: the chain rule through its explicit
    compression rate, its valves' area schedules, and its force's rate entering the mechanics."""
    f, ip = P.f, P.i
    sh = strut_header(ip, s)
    zt, zdt = mech.compression_rate(s, t, y, f, ip)
    r0 = ip[sh + ST_MASS]
    for r in range(r0, ip[sh + ST_STATES_END]):
        fx[r] = zt * gz[r] + zdt * gzd[r]
    iq = ip[sh + ST_QUADRATURES]
    for r in range(iq, iq + SQ_W_ELEMENTS + 1):
        fx[r] = zt * gz[r] + zdt * gzd[r]
    z, _ = mech.compression(s, t, y, f, ip)
    schedule_rate(t, y, z, f, ip, sh, fx)
    mech.force_rate(s, zt * fz + zdt * ezd, f, ip, fx)


@compiled(kernel=True)
def system_jacobian(t, y, P, hist, f0, jac, ytmp, ftmp, atol, rtol, signs):
    r"""Jacobian of :func:`system_rhs` over the dynamic states; returns the right-hand-side evaluations it used.

    Analytic: the masses, energies and Maxwell branches of every strut (:func:`gas_jacobian`), including
    how a strut's force enters the mechanics (:math:`\partial F/\partial U_r = (\kappa-1)A_{T,r}/V_r`,
    :math:`\partial F/\partial q_k = 1`, through the mechanics' ``force_partial``), and the
    mechanical states by the chain rule: a strut sees them only through its :math:`z_s` and :math:`\dot z_s`,

    .. math:: \frac{\partial f}{\partial y_c} = \sum_s \frac{\partial f}{\partial z_s}\frac{\partial z_s}{\partial y_c}
              + \frac{\partial f}{\partial\dot z_s}\frac{\partial\dot z_s}{\partial y_c} + (\text{the mechanics' own terms})

    (:func:`gas_jacobian`, :func:`elements_partials`; the mechanics' ``compression_gradient`` and
    ``own_jacobian``). A Jenkins element's tangent and a table's slope are taken in the direction
    :math:`\dot z` moves, as the forward differences of :func:`jacobian_signs` see them. A mechanics
    without ``compression_gradient`` gets direction-aware forward differences of its columns.
    ``ytmp``, ``ftmp``: work arrays.
    """
    return _state_jacobian(t, y, P, hist, f0, jac, ftmp, ytmp, ftmp, atol, rtol, signs, False)


@compiled(kernel=True)
def system_derivatives(t, y, P, hist, f0, jac, fx, ytmp, ftmp, atol, rtol, signs, dt, analytic):
    r""":func:`system_jacobian` into ``jac`` and :math:`\partial f/\partial t` into ``fx``; returns the right-hand sides used.

    :math:`\partial f/\partial t` is analytic where the mechanics gives ``compression_rate``:
    :math:`\partial f/\partial t = \sum_s f_{z_s}\,\partial z_s/\partial t + f_{\dot z_s}\,\partial\dot z_s/\partial t`
    plus the valves' area schedules (:func:`schedule_rate`), the struts' force rates entering the
    mechanics (``force_rate``) and the mechanics' own terms (``own_time_partial``: a tire, which the
    road enters), e.g. :math:`\partial z/\partial t = \dot u`, :math:`\partial\dot z/\partial t = \ddot u`
    on the rig. Else a forward difference over ``dt`` [s] (> 0; in the direction of
    :func:`jacobian_signs`) from ``f0 = f(t, y)``. ``analytic=False``: forward differences of every
    column and of time (the reference the analytic parts are tested against).
    """
    f, ip = P.f, P.i
    if analytic:
        with_time = mech.analytic(ip)
        nfev = _state_jacobian(t, y, P, hist, f0, jac, fx, ytmp, ftmp, atol, rtol, signs, with_time)
        if with_time:
            mech.own_time_partial(t, y, f, ip, fx)
            return nfev
    else:
        jacobian_signs(t, y, P, signs)
        nfev = fd_jacobian_columns(t, y, P, hist, f0, jac, ytmp, ftmp, atol, rtol, signs, 0, ip[SYS_N_DYNAMIC])
    d = jacobian_signs(t, y, P, signs) * dt
    system_rhs(t + d, y, P, hist, ftmp)
    for i in range(len(y)):
        fx[i] = (ftmp[i] - f0[i]) / d
    return nfev + 1


# -- switching functions ------------------------------------------------------------------------------------------


@compiled(inline="always")
def mechanics_switches(ip):
    """Index of the first friction switching function in :func:`system_switches` (after every strut's valves'
    :data:`N_SWITCHES` each): per strut with Jenkins elements the compression's turning point, then one per element."""
    return ip[SYS_VALVE_SWITCHES]


@compiled(inline="always")
def switch_count(ip):
    """Number of switching functions of :func:`system_switches`: :data:`N_SWITCHES` per valve, and per strut with
    Jenkins elements one per element and one for the turning points of its compression."""
    return ip[SYS_SWITCHES]


@compiled(inline="always")
def switch_floors(P, rtol, atol, floor):
    """Below these magnitudes at both ends of a step a sign change of :func:`system_switches` is noise
    (a motion that has died out, equal pressures at rest): ten times the relative tolerance, and for
    a strut's :math:`\\dot z` ten times the mechanics' ``turning_floor`` (the absolute tolerance of its first velocity),
    for a controller's signal (a product of two velocities) ten times that tolerance times the velocity's scale
    (the tolerance over ``rtol``): a switch the integrator passed over unseen would change the area's rate
    within a step whose stages do not see it."""
    f, ip = P.f, P.i
    for k in range(len(floor)):
        floor[k] = 10.0 * rtol
    if ip[SYS_MECH_STATES] == ip[SYS_N_DYNAMIC]:
        return
    for s in range(ip[SYS_STRUTS]):
        sh = strut_header(ip, s)
        j = ip[sh + ST_FRICTION_SWITCHES]
        if j >= 0:
            floor[j] = 10.0 * mech.turning_floor(s, atol, f, ip)
        v = mech.turning_floor(s, atol, f, ip)
        for c in range(ip[sh + ST_CONTROLS]):
            floor[ip[sh + ST_CONTROL_SWITCHES] + c] = 10.0 * v * v / rtol
            th = f[ip[sh + ST_CONTROL_PARAMETERS] + c * CT_SIZE + CT_THRESHOLD]
            if th > 0.0:  # a frequency-selective one: its signal's scale is the threshold squared
                floor[ip[sh + ST_CONTROL_SWITCHES] + c] = 10.0 * rtol * th * th
        for k in range(2 * ip[sh + ST_LEVEL]):  # the filtered height's: ten times its absolute tolerance
            floor[ip[sh + ST_LEVEL_SWITCHES] + k] = 10.0 * atol[ip[sh + ST_LEVEL_STATES] + LS_HEIGHT]


@compiled(inline="always")
def _valve_switches(y, z, f, ip, sh, g):
    """The strut's valves' switching functions into ``g`` (:func:`system_switches`)."""
    j0 = ip[sh + ST_SWITCHES]
    for k in range(ip[sh + ST_VALVES]):
        j = j0 + N_SWITCHES * k
        pa_ = chamber_pressure(y, f, ip, sh, ip[ip[sh + ST_VALVE_FROM] + k], z)
        pb_ = chamber_pressure(y, f, ip, sh, ip[ip[sh + ST_VALVE_TO] + k], z)
        hi, lo = (pa_, pb_) if pa_ >= pb_ else (pb_, pa_)
        pn = 1.0 / hi if hi > 0.0 else 1.0
        g[j + VS_REVERSAL] = (pa_ - pb_) * pn
        g[j + VS_LAMINAR] = 1.0
        g[j + VS_OPENING] = 1.0
        g[j + VS_FULL_OPEN] = 1.0
        code = ip[ip[sh + ST_VALVE_LAW] + k]
        if code == LINEAR:
            continue
        o = ip[sh + ST_VALVE_PARAMETERS] + k * VP_SIZE
        if hi > 0.0:
            g[j + VS_LAMINAR] = lo / hi - f[o + VP_LAMINAR_PRESSURE_RATIO]
        if code == PRESSURE_LIMITING:
            g[j + VS_OPENING] = ((hi - lo) - f[o + VP_OPENING_PRESSURE]) * pn
            if f[o + VP_AREA_RESILIENCE] > 0.0:
                g[j + VS_FULL_OPEN] = (
                    (hi - lo) - f[o + VP_OPENING_PRESSURE] - f[o + VP_MAX_AREA] / f[o + VP_AREA_RESILIENCE]
                ) * pn


@compiled(kernel=True)
def system_switches(t, y, P, hist, g):
    r"""Switching functions into ``g`` (:func:`switch_count` of them): where one changes sign the
    right-hand side has a kink (its derivative jumps), and the integrator lands a step there.

    Per valve (:data:`~airspring.numerics.blocks.VALVE_SWITCHES`), with :math:`\pi = p_{min}/p_{max}` and
    :math:`\Delta p = p_{max} - p_{min}`: :math:`(p_a - p_b)/p_{max}` (the flow reverses: the enthalpy it
    carries switches from one chamber's temperature to the other's), :math:`\pi - \pi_{lam}` (the orifice
    law's laminar branch: its slope in :math:`\pi` is twice the orifice law's there), and for a
    pressure-limiting valve (eq. (23)) :math:`(\Delta p - \Delta p_{open})/p_{max}` and
    :math:`(\Delta p - \Delta p_{open} - A_{max}/s)/p_{max}` (where its area starts to grow and where
    it is fully open). The switches a law does not have give 1. All of these are relative: the
    integrator ignores a sign change within its noise (:func:`switch_floors`).

    After every strut's valves, per strut with Jenkins elements (``hist``: their forces at the step's
    start): :math:`\dot z` [m/s] where the mechanics has states (the compression turns, and a slipping
    element sticks again; the exact update of the histories needs a monotone compression within a step:
    on the rig the turning points of the excitation are steps' stops already, so 1 there), then per
    element :math:`1 - |f_0 + k(z - z_0)|/F_s` (it starts to slip). Then per controller its signal
    :func:`control_signal` [m^2/s^2]: its command switches where it changes sign.
    """
    f, ip = P.f, P.i
    moving = ip[SYS_MECH_STATES] != ip[SYS_N_DYNAMIC]
    for s in range(ip[SYS_STRUTS]):
        sh = strut_header(ip, s)
        z, zdot = mech.compression(s, t, y, f, ip)
        _valve_switches(y, z, f, ip, sh, g)
        jc = ip[sh + ST_CONTROL_SWITCHES]
        for c in range(ip[sh + ST_CONTROLS]):
            g[jc + c] = control_signal(s, c, t, y, f, ip, sh)
        if ip[sh + ST_LEVEL] == 1:
            g[ip[sh + ST_LEVEL_SWITCHES]], g[ip[sh + ST_LEVEL_SWITCHES] + 1] = level_switches(y, f, ip, sh)
        j = ip[sh + ST_FRICTION_SWITCHES]
        if j < 0:
            continue
        g[j] = zdot if moving else 1.0
        nj, ok, of, oh = (
            ip[sh + ST_JENKINS],
            ip[sh + ST_JENKINS_STIFFNESS],
            ip[sh + ST_JENKINS_SLIP],
            ip[sh + ST_HISTORY],
        )
        z0 = hist[oh + nj]
        for k in range(nj):
            g[j + 1 + k] = 1.0 - abs(hist[oh + k] + f[ok + k] * (z - z0)) / f[of + k]


@compiled(kernel=True)
def system_accept(t, y, P, hist):
    """After an accepted step ending at ``t``: exact update of every strut's Jenkins histories."""
    f, ip = P.f, P.i
    for s in range(ip[SYS_STRUTS]):
        z, _ = mech.compression(s, t, y, f, ip)
        update_strut_jenkins(z, f, ip, strut_header(ip, s), hist)


# -- outputs ------------------------------------------------------------------------------------------------------


def output_count(P: KernelParams) -> int:
    """Columns of a :func:`system_output` row of the packed system ``P``: every strut's, then the mechanics'
    (its ``OUTPUTS``, or its ``output_count(ip)`` where they follow from its parameters)."""
    module = _mechanics.spec(int(P.i[SYS_MODE])).module
    own = module.output_count(P.i) if hasattr(module, "output_count") else len(module.OUTPUTS)
    return int(P.i[SYS_MECH_OUTPUTS]) + int(own)


def n_outputs(n: int, mode: int = PRESCRIBED, nc: int = 0, nl: int = 0) -> int:
    """Columns of a :func:`system_output` row of a one-strut system: the fixed ones, p, T and the wall's T per
    chamber, area and command per controlled valve (``nc``), :data:`LEVEL_OUTPUTS` per level controller (``nl``),
    the mechanics' outputs."""
    return len(OUTPUT_FIXED) + 3 * n + 2 * nc + len(LEVEL_OUTPUTS) * nl + len(_mechanics.spec(mode).outputs)


def output_fields(out: np.ndarray, n: int, mode: int = PRESCRIBED, nc: int = 0, nl: int = 0) -> dict:
    """The columns of :func:`system_output` rows of a one-strut system by name: z, force, force_gas,
    force_elements [SI], pressure, temperature and wall_temperature (one column per chamber; the ambient where
    the wall is held there); zdot as well; then the outputs of the mechanics (e.g. ``body``, ``tire_force`` of
    the quarter car) under their names; with ``nc`` controlled valves ``valve_area`` and ``valve_command`` [m^2]
    (one column per controlled valve); with a level controller (``nl`` = 1) the :data:`LEVEL_OUTPUTS`."""
    k = len(OUTPUT_FIXED)
    fields = {name: out[:, j] for j, name in enumerate(OUTPUT_FIXED)}
    fields["pressure"] = out[:, k : k + n]
    fields["temperature"] = out[:, k + n : k + 2 * n]
    fields["wall_temperature"] = out[:, k + 2 * n : k + 3 * n]
    if nc:
        fields["valve_area"] = out[:, k + 3 * n : k + 3 * n + nc]
        fields["valve_command"] = out[:, k + 3 * n + nc : k + 3 * n + 2 * nc]
    k0 = k + 3 * n + 2 * nc
    for j, name in enumerate(LEVEL_OUTPUTS[: len(LEVEL_OUTPUTS) * nl]):
        fields[name] = out[:, k0 + j]
    for j, name in enumerate(_mechanics.spec(mode).outputs):
        fields[name] = out[:, k0 + len(LEVEL_OUTPUTS) * nl + j]
    return fields


@compiled(inline="always")
def _level_output(y, f, ip, sh, row, k):
    """The level controller's :data:`LEVEL_OUTPUTS` into ``row[k:]``."""
    i0, im = ip[sh + ST_LEVEL_STATES], ip[sh + ST_MASS]
    fill, bleed = level_flows(y, f, ip, sh)
    mass = 0.0
    for r in range(ip[sh + ST_CHAMBERS]):
        mass += y[im + r]
    row[k], row[k + 1], row[k + 2] = y[i0 + LS_HEIGHT], fill - bleed, mass
    row[k + 3], row[k + 4] = y[i0 + LS_AIR_FED], y[i0 + LS_ENTHALPY_FED]


@compiled(kernel=True)
def system_output(t, y, P, hist, row):
    """Output row: per strut z [m], zdot [m/s], F, F_gas, F_elements [N], p_1..p_n [Pa], T_1..T_n [K], the walls'
    T_W,1..T_W,n [K] (:data:`~airspring.numerics.blocks.STRUT_OUTPUT`), its controlled valves' areas and commands
    [m^2]; then the mechanics' outputs."""
    f, ip = P.f, P.i
    for s in range(ip[SYS_STRUTS]):
        sh = strut_header(ip, s)
        z, zdot = mech.compression(s, t, y, f, ip)
        fg = gas_force(y, z, f, ip, sh)
        fe = element_force(y, z, zdot, f, ip, sh, hist)
        k = ip[sh + ST_OUTPUTS]
        row[k + SO_Z], row[k + SO_ZDOT], row[k + SO_FORCE] = z, zdot, fg + fe
        row[k + SO_FORCE_GAS], row[k + SO_FORCE_ELEMENTS] = fg, fe
        n = ip[sh + ST_CHAMBERS]
        fo = ip[sh + ST_FLOATS]
        cv = f[fo + SF_GAS_CONSTANT] / (f[fo + SF_KAPPA] - 1.0)
        for r in range(n):
            row[k + SO_PRESSURE + r] = chamber_pressure(y, f, ip, sh, r, z)
            row[k + SO_PRESSURE + n + r] = chamber_temperature(y, ip, sh, r, cv)
            row[k + SO_PRESSURE + 2 * n + r] = wall_temperature(y, f, ip, sh, r)
        nc, i0 = ip[sh + ST_CONTROLS], ip[sh + ST_CONTROL_STATES]
        for c in range(nc):
            o = ip[sh + ST_CONTROL_PARAMETERS] + c * CT_SIZE
            row[k + SO_PRESSURE + 3 * n + c] = y[i0 + c]
            on = control_signal(s, c, t, y, f, ip, sh) > 0.0
            row[k + SO_PRESSURE + 3 * n + nc + c] = f[o + CT_ON_AREA] if on else f[o + CT_OFF_AREA]
        if ip[sh + ST_LEVEL] == 1:
            _level_output(y, f, ip, sh, row, k + SO_PRESSURE + 3 * n + 2 * nc)
    mech.output(t, y, f, ip, row, ip[SYS_MECH_OUTPUTS])
