r"""Heat transfer through the chamber wall (docs/model.md, section 3; paper eqs. (9), (10)).

The wall has no thermal inertia (the paper neglects the heat capacity of the metal): the
heat flow into chamber :math:`i` is Newton's law of cooling against the ambient.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 3.
"""
from .._jit import compiled

__all__ = ["wall_heat_flow"]


@compiled(inline="always")
def wall_heat_flow(h, wall_area, t_ambient, t_gas):
    r"""Heat flow into the gas through the wall.

    .. math:: \dot Q_i = h\, A_{W,i}\, (T_a - T_i)

    Parameters
    ----------
    h : float
        Overall heat transfer coefficient [W/(m^2 K)].
    wall_area : float
        Wall area :math:`A_{W,i}` [m^2].
    t_ambient, t_gas : float
        Ambient and gas temperature [K].

    Returns
    -------
    float
        :math:`\dot Q_i` [W], positive into the gas.
    """
    return h * wall_area * (t_ambient - t_gas)
