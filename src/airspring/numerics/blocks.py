r"""The blocks of a system and their named slots: the packed layout declared once, by name.

A system is a set of blocks joined by connectors, in the manner of Cantera's ``ReactorNet``: one
**mechanics** (:mod:`airspring.numerics.mechanics`: a prescribed stroke, a mass on a moving base, a
quarter car, a general multibody vehicle) and one or more **struts** (an LFD each: its chambers,
valves and bellows elements), each strut attached to the mechanics by its own compression
:math:`z_s` and compression rate :math:`\dot z_s`, and pushing back on it with its force
:math:`F_s`. Each block owns a span of the state vector, of the packed float array ``f`` and of the
integer array ``ip``, found at its offsets.

Compiled code cannot hold Python objects, so a block is read through integer *slots*: ``ip[sh +
ST_CHAMBERS]`` is the number of chambers of the strut whose header starts at ``sh``,
``f[fo + SF_KAPPA]`` its gas's ratio of heat capacities. The slots are declared here, as
:class:`Record` s of names with a description each, and :func:`generate_slots` writes them as plain
integer constants into ``_slots.py`` (numba freezes module globals as compile-time constants, so a
named slot costs nothing); ``python -m airspring.numerics.blocks`` regenerates it and a test checks
that it is current. :func:`airspring.numerics.kernels.pack` fills the arrays by the same names.

The records:

* :data:`SYSTEM` -- the system's integer header at ``ip[0]``: the number of struts and where their
  headers are, the mechanics' code and the spans of its states, quadratures, floats and integers,
  the switching functions, the excitation;
* :data:`EXCITATION` -- the excitation's fixed floats at ``f[0]`` (harmonic amplitude, frequency,
  offset, phase);
* :data:`STRUT` -- one strut's integer header: its counts and the offsets of its arrays in ``f``
  and ``ip``, its states, quadratures, Jenkins histories, output columns and switching functions;
* :data:`STRUT_FLOATS` -- one strut's fixed floats (gas, ambient, linear bellows);
* :data:`VALVE` -- one valve's parameter block (the law's keywords of
  :data:`airspring.physics.valves.PARAMETER_LAYOUT`, then :math:`\psi(\pi_{lam})`);
* :data:`HEAT` -- one chamber's heat-transfer law and wall (:mod:`airspring.physics.heat`);
* :data:`CONTROL` -- one valve controller (:mod:`airspring.physics.control`), with the band-pass of a
  frequency-selective one;
* :data:`STRUT_OUTPUT` -- the fixed output columns of a strut (then its pressures and temperatures, then its
  controlled valves' areas and commands);
* :data:`VALVE_SWITCHES` -- the switching functions of one valve (a controller has one: its signal);
* :data:`LEVEL`, :data:`LEVEL_STATES` -- a level controller (:mod:`airspring.physics.level`) and its states.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..physics.valves import PARAMETER_LAYOUT

__all__ = [
    "Record",
    "SYSTEM",
    "EXCITATION",
    "STRUT",
    "STRUT_FLOATS",
    "VALVE",
    "HEAT",
    "CONTROL",
    "STRUT_QUADRATURES",
    "STRUT_OUTPUT",
    "VALVE_SWITCHES",
    "MULTIBODY",
    "LEVEL",
    "LEVEL_STATES",
    "RECORDS",
    "generate_slots",
    "SLOTS",
]


@dataclass(frozen=True)
class Record:
    """A fixed set of named slots: ``prefix`` + the upper-cased name is each slot's constant, ``<prefix>SIZE`` the count."""

    title: str
    prefix: str
    slots: tuple  # (name, description) pairs

    @property
    def names(self) -> tuple:
        return tuple(name for name, _ in self.slots)

    @property
    def size(self) -> int:
        return len(self.slots)

    def index(self, name: str) -> int:
        """The slot of ``name`` (ValueError naming the record and its slots if there is none)."""
        try:
            return self.names.index(name)
        except ValueError:
            raise ValueError(f"{self.title}: no slot {name!r}; expected one of {list(self.names)}") from None

    def constant(self, name: str) -> str:
        return f"{self.prefix}{name.upper()}"


SYSTEM = Record(
    "system header (ip[0:])",
    "SYS_",
    (
        ("struts", "number of struts"),
        ("strut_headers", "ip index of the first strut's header (each STRUT_SIZE long)"),
        ("mode", "the mechanics' code (airspring.numerics.mechanics)"),
        ("mech_states", "index of the mechanics' first state in y"),
        ("mech_quadratures", "index of the mechanics' first quadrature in y"),
        ("mech_floats", "f index of the mechanics' float block"),
        ("mech_ints", "ip index of the mechanics' integer block"),
        ("mech_outputs", "output column of the mechanics' first output"),
        ("n_dynamic", "number of dynamic states (the quadratures follow them)"),
        ("jenkins", "Jenkins elements of all struts"),
        ("valve_switches", "switching functions of all valves (the friction's follow them)"),
        ("switches", "switching functions in all"),
        ("excitation_kind", "HARMONIC or SAMPLED"),
        ("excitation_knots", "knots of a sampled excitation"),
        ("excitation_tracks", "tracks of a sampled excitation (one spline each over the same knots)"),
        ("excitation_times", "f index of a sampled excitation's knots"),
        ("excitation_coefficients", "f index of its spline coefficients (4 per knot, track after track)"),
    ),
)

EXCITATION = Record(
    "excitation floats (f[0:])",
    "EX_",
    (
        ("amplitude", "harmonic amplitude [m]"),
        ("frequency", "harmonic frequency [Hz]"),
        ("offset", "harmonic mean [m]"),
        ("phase", "harmonic phase [rad]"),
    ),
)

STRUT = Record(
    "strut header (ip[sh:])",
    "ST_",
    (
        ("chambers", "number of chambers n"),
        ("valves", "number of valves"),
        ("maxwell", "number of Maxwell branches"),
        ("jenkins", "number of Jenkins elements"),
        ("table_stride", "knots reserved per chamber area table"),
        ("schedule_stride", "knots reserved per valve area schedule"),
        ("damper_knots", "knots of the summed damper table"),
        ("floats", "f index of the strut's fixed floats (STRUT_FLOATS)"),
        ("volume", "f index of the chambers' volumes at z = 0 [m^3]"),
        ("wall_area", "f index of the chambers' wall areas [m^2]"),
        ("displacement_z", "f index of the displacement-area tables' knots [m]"),
        ("displacement_area", "f index of their areas [m^2]"),
        ("displacement_integral", "f index of their running integrals [m^3]"),
        ("bearing_z", "f index of the bearing-area tables' knots [m]"),
        ("bearing_area", "f index of their areas [m^2]"),
        ("valve_parameters", "f index of the valves' parameter blocks (VALVE_SIZE each)"),
        ("schedule_time", "f index of the valves' area schedules' times [s]"),
        ("schedule_area", "f index of their areas [m^2]"),
        ("jenkins_stiffness", "f index of the Jenkins stiffnesses [N/m]"),
        ("jenkins_slip", "f index of the Jenkins slip forces [N]"),
        ("maxwell_stiffness_rate", "f index of the Maxwell branches' c_k = k_k [N/m]"),
        ("maxwell_tau", "f index of the Maxwell relaxation times [s]"),
        ("damper_velocity", "f index of the damper table's velocities [m/s]"),
        ("damper_force", "f index of its forces [N]"),
        ("displacement_knots", "ip index of the displacement tables' knot counts (per chamber)"),
        ("bearing_knots", "ip index of the bearing tables' knot counts (per chamber)"),
        ("valve_law", "ip index of the valves' law codes"),
        ("valve_from", "ip index of the valves' first chambers"),
        ("valve_to", "ip index of the valves' second chambers"),
        ("schedule_knots", "ip index of the valves' schedule lengths (0: none)"),
        ("mass", "index of the chambers' masses in y [kg]"),
        ("energy", "index of the chambers' internal energies in y [J]"),
        ("maxwell_force", "index of the Maxwell branch forces in y [N]"),
        ("quadratures", "index of the strut's quadratures in y (STRUT_QUADRATURES)"),
        ("history", "index of the strut's Jenkins histories in hist (forces, then z_0)"),
        ("outputs", "output column of the strut's first output (STRUT_OUTPUT)"),
        ("switches", "index of the strut's first valve switching function"),
        ("friction_switches", "index of its turning point's switching function (slip onsets follow)"),
        ("heat_law", "ip index of the chambers' heat-transfer law codes (airspring.physics.heat)"),
        ("heat_modes", "ip index of the chambers' numbers of heat-law states"),
        ("heat_state", "ip index of the chambers' first heat-law states, counted from heat_states"),
        ("wall_state", "ip index of the chambers' wall temperatures, counted from wall_states (-1: held at ambient)"),
        ("heat_parameters", "f index of the chambers' heat-law blocks (HEAT_SIZE each)"),
        ("heat_stride", "modes reserved per chamber in the heat-law pole and residue tables"),
        ("heat_poles", "f index of the chambers' dimensionless heat-law poles"),
        ("heat_residues", "f index of their residues"),
        ("heat_states", "index of the strut's first heat-law state in y [K]"),
        ("wall_states", "index of the strut's first wall temperature in y [K]"),
        ("controls", "number of controllers (airspring.physics.control)"),
        ("valve_control", "ip index of the valves' controller indices (-1: the valve's own area)"),
        ("control_parameters", "f index of the controllers' blocks (CONTROL_SIZE each)"),
        ("control_switches", "index of the strut's first controller switching function"),
        ("control_states", "index of the strut's first controlled valve area in y [m^2]"),
        ("states_end", "index past the strut's last state in y"),
        ("level", "number of level controllers, 0 or 1 (airspring.physics.level)"),
        ("level_parameters", "f index of the level controller's block (LEVEL)"),
        ("level_chamber", "the chamber the level controller feeds and bleeds"),
        ("level_switches", "index of the level controller's switching functions (fill, then bleed)"),
        ("level_states", "index of the level controller's states in y (LEVEL_STATES; before states_end)"),
        ("control_filters", "index of the strut's first controller filter state in y (after the valve areas)"),
        (
            "control_filter_offset",
            "ip index of the controllers' first filter states counted from control_filters (-1: none), "
            "their section coefficients at the same offsets from control_filter_coefficients",
        ),
        ("control_filter_coefficients", "f index of the filters' section coefficients (a_j, b_j per section)"),
    ),
)

STRUT_FLOATS = Record(
    "strut floats (f[ip[sh + ST_FLOATS]:])",
    "SF_",
    (
        ("kappa", "ratio of heat capacities [-]"),
        ("gas_constant", "specific gas constant [J/(kg K)]"),
        ("ambient_pressure", "[Pa]"),
        ("ambient_temperature", "[K]"),
        ("stiffness", "linear bellows spring [N/m]"),
        ("damping", "linear bellows damper [N s/m]"),
        ("critical_ratio", "critical pressure ratio pi*(kappa) [-]"),
    ),
)

VALVE = Record(
    "valve parameters (f[ip[sh + ST_VALVE_PARAMETERS] + k * VP_SIZE:])",
    "VP_",
    tuple(
        [(name, f"the law's {name.replace('_', ' ')} (airspring.physics.valves)") for name in PARAMETER_LAYOUT]
        + [("psi_laminar", "psi(pi_lam) of the orifice law [-]")]
    ),
)

#: one chamber's heat-transfer block (:mod:`airspring.physics.heat`): its law's parameters and its wall
HEAT = Record(
    "chamber heat transfer (f[ip[sh + ST_HEAT_PARAMETERS] + r * HT_SIZE:])",
    "HT_",
    (
        ("coefficient", "constant law: h [W/(m^2 K)]"),
        ("conductivity", "conduction law: effective conductivity [W/(m K)]"),
        ("length_factor", "conduction law: c_g, the length l = c_g V / A_W [-]"),
        ("steady_nusselt", "conduction law: h_0 = H(0) l^2 / (lambda V) [-]"),
        ("wall_capacity", "heat capacity of a wall that stores heat [J/K]"),
        ("outer_conductance", "h_o A_o from such a wall to the ambient [W/K]"),
    ),
)

#: one controller's block (:mod:`airspring.physics.control`): its areas, its lag and its switching signal's weights
CONTROL = Record(
    "valve controller (f[ip[sh + ST_CONTROL_PARAMETERS] + c * CT_SIZE:])",
    "CT_",
    (
        ("on_area", "area commanded while the signal is positive [m^2]"),
        ("off_area", "area commanded otherwise [m^2]"),
        ("time_constant", "the actuator's first-order lag tau [s]"),
        ("w_bb", "the signal's weight of v_b^2 [-]"),
        ("w_bw", "the signal's weight of v_b v_w [-]"),
        ("w_ww", "the signal's weight of v_w^2 [-]"),
        ("sections", "second-order sections of the stroke rate's band-pass (0: no filter)"),
        ("section_gain", "each section's gain g [rad/s]"),
        ("threshold", "the band-passed stroke rate's amplitude at which the signal 2e - A_th^2 changes sign [m/s]"),
        ("envelope_time", "lag of the mean-square envelope e [s]"),
    ),
)

#: the quadratures of a strut (:data:`STRUT` ``quadratures``): work on the gas by the volume change, heat into
#: the gas, work of the gas force and of the bellows elements [J]
STRUT_QUADRATURES = Record(
    "strut quadratures (y[ip[sh + ST_QUADRATURES]:])",
    "SQ_",
    (
        ("w_pv", "work done on the gas by the volume change [J]"),
        ("q_in", "heat into the gas [J]"),
        ("w_gas", "work of the gas force [J]"),
        ("w_elements", "work of the bellows elements [J]"),
    ),
)

#: the level controller's block (:mod:`airspring.physics.level`)
LEVEL = Record(
    "level controller (f[ip[sh + ST_LEVEL_PARAMETERS]:])",
    "LC_",
    (
        ("height", "target extension -z [m]"),
        ("dead_band", "half-width of the band around it [m]"),
        ("fill_rate", "mass flow fed below the band [kg/s]"),
        ("bleed_rate", "mass flow bled above the band [kg/s]"),
        ("delay", "time constant of the height signal's first-order lag [s]"),
    ),
)

#: the level controller's states (:data:`STRUT` ``level_states``)
LEVEL_STATES = Record(
    "level controller states (y[ip[sh + ST_LEVEL_STATES]:])",
    "LS_",
    (
        ("height", "filtered extension -z [m]"),
        ("air_fed", "net air mass fed into the chamber [kg]"),
        ("enthalpy_fed", "net enthalpy fed with it [J]"),
    ),
)

STRUT_OUTPUT = Record(
    "strut outputs (row[ip[sh + ST_OUTPUTS]:])",
    "SO_",
    (
        ("z", "compression [m]"),
        ("zdot", "compression rate [m/s]"),
        ("force", "LFD force [N]"),
        ("force_gas", "gas force [N]"),
        ("force_elements", "force of the bellows elements [N]"),
        (
            "pressure",
            "first chamber's pressure [Pa] (one column per chamber, then the gas and the wall temperatures [K])",
        ),
    ),
)

VALVE_SWITCHES = Record(
    "switching functions of a valve",
    "VS_",
    (
        ("reversal", "(p_a - p_b)/p_max: the flow reverses"),
        ("laminar", "pi - pi_lam: the orifice law's laminar branch begins"),
        ("opening", "a pressure-limiting valve starts to open"),
        ("full_open", "a pressure-limiting valve is fully open"),
    ),
)

#: the integer block of the multibody mechanics (:mod:`airspring.numerics.mechanics.multibody`): its sizes and
#: the offsets of its arrays from the start of its float block
MULTIBODY = Record(
    "multibody integers (ip[ip[SYS_MECH_INTS]:])",
    "MB_",
    (
        ("dofs", "number of generalized coordinates n"),
        ("contacts", "number of tire contacts"),
        ("mass", "generalized masses [kg or kg m^2] (n)"),
        ("load", "constant generalized forces, e.g. gravity [N or N m] (n)"),
        ("stiffness", "stiffness matrix K, row-major (n x n)"),
        ("damping", "damping matrix C, row-major (n x n)"),
        ("strut_kinematics", "z_s = z_eq,s + G_s . x: G row-major (struts x n)"),
        ("static_compression", "z_eq,s [m] (struts)"),
        ("contact_kinematics", "contact deflection d_k = w_k(t) - H_k . x: H row-major (contacts x n)"),
        ("preload", "static contact forces [N] (contacts)"),
        ("contact_stiffness", "[N/m] (contacts)"),
        ("contact_damping", "[N s/m] (contacts)"),
        ("delay", "road input delays [s] (contacts)"),
        ("sign", "road input signs, +1 or -1 (contacts)"),
        ("track", "ip index of the contacts' road tracks (contacts)"),
        ("strut_body", "v_b,s = B_s . v, the body point's velocity at each strut: B row-major (struts x n); -1: none"),
        (
            "strut_wheel",
            "v_w,s = W_s . v, the wheel point's velocity at each strut: W row-major (struts x n); -1: none",
        ),
    ),
)

RECORDS = (
    SYSTEM,
    EXCITATION,
    STRUT,
    STRUT_FLOATS,
    VALVE,
    HEAT,
    CONTROL,
    STRUT_QUADRATURES,
    STRUT_OUTPUT,
    VALVE_SWITCHES,
    MULTIBODY,
    LEVEL,
    LEVEL_STATES,
)


def generate_slots() -> str:
    """Source of ``_slots.py``: every record's slots as integer constants, with their descriptions."""
    lines = [
        '"""Generated by airspring.numerics.blocks.generate_slots from its records: do not edit;',
        'run ``python -m airspring.numerics.blocks`` after changing a record."""',
    ]
    names = []
    for rec in RECORDS:
        lines += ["", f"# {rec.title}"]
        for k, (name, doc) in enumerate(rec.slots):
            lines.append(f"{rec.constant(name)} = {k}  # {doc}")
            names.append(rec.constant(name))
        lines.append(f"{rec.prefix}SIZE = {rec.size}")
        names.append(f"{rec.prefix}SIZE")
    lines += ["", "__all__ = ["] + [f'    "{n}",' for n in names] + ["]"]  # as ruff formats it
    return "\n".join(lines) + "\n"


SLOTS = Path(__file__).with_name("_slots.py")


if __name__ == "__main__":
    SLOTS.write_text(generate_slots())
    print(f"wrote {SLOTS}")
