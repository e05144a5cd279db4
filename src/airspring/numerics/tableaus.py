r"""The Rosenbrock methods of the integrator as data (:class:`Tableau`), and the generator of their stage code.

:mod:`airspring.numerics.rosenbrock` explains the stage equation. The stages of each method are
spelled out with the coefficients as literals in the generated module
:mod:`airspring.numerics._stages` (``python -m airspring.numerics.tableaus`` rewrites it; a test
checks that it is current): a loop over the tableau costs 10-20 % more per step on the rig.

References
----------
Hairer & Wanner, *Solving Ordinary Differential Equations II*, section IV.7 (Rodas4, ``rodas.f``);
G. Steinebach, "Construction of Rosenbrock-Wanner method Rodas5P and numerical benchmarks within
the Julia Differential Equations package", *BIT Numer. Math.* 63, 27 (2023) (Rodas5P).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

__all__ = ["Tableau", "RODAS4", "RODAS5P", "METHODS", "STAGES", "generate_stages"]


class Tableau(NamedTuple):
    r"""A stiffly accurate Rosenbrock method in the transformed form (the module's stage equation).

    ``gamma``: :math:`\gamma`; ``a``, ``C`` (``s x s``, strictly lower): :math:`a_{ij}`,
    :math:`C_{ij}`; ``c``, ``d`` (``s``): :math:`c_i`, :math:`d_i`; ``chain``: the first stage whose
    argument is the previous stage's argument plus the previous :math:`k` (rows of ``a`` from it
    on are unused); ``dense`` (``3 x s``): the continuous output
    :math:`y(t + \theta h) = (1-\theta) y_0 + \theta\,(y_1 + (1-\theta)(q_1 + \theta (q_2 + \theta q_3)))`,
    :math:`q_r = \sum_j \mathrm{dense}_{rj} k_j`; ``error_order``: the power of :math:`h` of the
    error estimate (embedded order + 1), the step-size controller's exponent is its inverse;
    ``code``: which generated stage function of :mod:`airspring.numerics._stages` computes its stages.
    """

    gamma: float
    a: np.ndarray
    C: np.ndarray
    c: np.ndarray
    d: np.ndarray
    chain: int
    dense: np.ndarray
    error_order: float
    code: int


def _lower(rows, s):
    m = np.zeros((s, s))
    for i, row in enumerate(rows, start=1):
        m[i, : len(row)] = row
    return m


def _dense_rows(rows, s):
    m = np.zeros((3, s))
    for i, row in enumerate(rows):
        m[i, : len(row)] = row
    return m


#: Rodas4 (Hairer & Wanner, ``rodas.f``)
RODAS4 = Tableau(
    gamma=0.25,
    a=_lower(
        [
            [1.544],
            [0.9466785280815826, 0.2557011698983284],
            [3.314825187068521, 2.896124015972201, 0.9986419139977817],
            [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950],
        ],
        6,
    ),
    C=_lower(
        [
            [-5.6688],
            [-2.430093356833875, -0.2063599157091915],
            [-0.1073529058151375, -9.594562251023355, -20.47028614809616],
            [7.496443313967647, -10.24680431464352, -33.99990352819905, 11.70890893206160],
            [8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136, -6.058818238834054],
        ],
        6,
    ),
    c=np.array([0.0, 0.386, 0.21, 0.63, 1.0, 1.0]),
    d=np.array([0.25, -0.1043, 0.1035, -0.03620000000000023, 0.0, 0.0]),
    chain=5,
    dense=_dense_rows(
        [
            [10.12623508344586, -7.487995877610167, -34.80091861555747, -7.992771707568823, 1.025137723295662],
            [-0.6762803392801253, 6.087714651680015, 16.43084320892478, 24.76722511418386, -6.594389125716872],
        ],
        6,
    ),
    error_order=4.0,
    code=0,
)

#: Rodas5P (Steinebach 2023)
RODAS5P = Tableau(
    gamma=0.21193756319429014,
    a=_lower(
        [
            [3.0],
            [2.849394379747939, 0.45842242204463923],
            [-6.954028509809101, 2.489845061869568, -10.358996098473584],
            [2.8029986275628964, 0.5072464736228206, -0.3988312541770524, -0.04721187230404641],
            [-7.502846399306121, 2.561846144803919, -11.627539656261098, -0.18268767659942256, 0.030198172008377946],
        ],
        8,
    ),
    C=_lower(
        [
            [-14.155112264123755],
            [-17.97296035885952, -2.859693295451294],
            [147.12150275711716, -1.41221402718213, 71.68940251302358],
            [165.43517024871676, -0.4592823456491126, 42.90938336958603, -5.961986721573306],
            [24.854864614690072, -3.0009227002832186, 47.4931110020768, 5.5814197821558125, -0.6610691825249471],
            [
                30.91273214028599,
                -3.1208243349937974,
                77.79954646070892,
                34.28646028294783,
                -19.097331116725623,
                -28.087943162872662,
            ],
            [
                37.80277123390563,
                -3.2571969029072276,
                112.26918849496327,
                66.9347231244047,
                -40.06618937091002,
                -54.66780262877968,
                -9.48861652309627,
            ],
        ],
        8,
    ),
    c=np.array([0.0, 0.6358126895828704, 0.4095798393397535, 0.9769306725060716, 0.4288403609558664, 1.0, 1.0, 1.0]),
    d=np.array(
        [
            0.21193756319429014,
            -0.42387512638858027,
            -0.3384627126235924,
            1.8046452872882734,
            2.325825639765069,
            0.0,
            0.0,
            0.0,
        ]
    ),
    chain=6,
    dense=_dense_rows(
        [
            [
                25.948786856663858,
                -2.5579724845846235,
                10.433815404888879,
                -2.3679251022685204,
                0.524948541321073,
                1.1241088310450404,
                0.4272876194431874,
                -0.17202221070155493,
            ],
            [
                -9.91568850695171,
                -0.9689944594115154,
                3.0438037242978453,
                -24.495224566215796,
                20.176138334709044,
                15.98066361424651,
                -6.789040303419874,
                -6.710236069923372,
            ],
            [
                11.419903575922262,
                2.8879645146136994,
                72.92137995996029,
                80.12511834622643,
                -52.072871366152654,
                -59.78993625266729,
                -0.15582684282751913,
                4.883087185713722,
            ],
        ],
        8,
    ),
    error_order=5.0,
    code=1,
)

#: the methods by name (``SolverOptions.method``)
METHODS = {"rodas5p": RODAS5P, "rodas4": RODAS4}


#: the generated stage functions
STAGES = Path(__file__).with_name("_stages.py")


def _literal(x: float) -> str:
    return repr(float(x))


def _stage_function(name: str, tab: Tableau) -> list[str]:
    s = len(tab.c)
    lines = [
        '@compiled(inline="always")',
        f"def stages_{name}(P, hist, t, h, y, f0, fx, jac, e, piv, n_jac, fac, K, ytmp, ftmp):",
        f'    """The {s} stages of :data:`~airspring.numerics.tableaus.{name.upper()}` into the rows of ``K``."""',
        "    n = len(y)",
        "    hinv = 1.0 / h",
        "    for i in range(n):",
        f"        K[0, i] = f0[i] + h * {_literal(tab.d[0])} * fx[i]",
        "    solve_stage(e, piv, n_jac, jac, fac, K[0])",
    ]
    for st in range(1, s):
        lines.append("    for i in range(n):")
        if st < tab.chain:
            terms = " + ".join(f"{_literal(tab.a[st, j])} * K[{j}, i]" for j in range(st))
            lines.append(f"        ytmp[i] = y[i] + {terms}")
        else:
            lines.append(f"        ytmp[i] += K[{st - 1}, i]")
        lines.append(f"    system_rhs(t + {_literal(tab.c[st])} * h, ytmp, P, hist, ftmp)")
        lines.append("    for i in range(n):")
        terms = " + ".join(f"{_literal(tab.C[st, j])} * K[{j}, i]" for j in range(st))
        dterm = f" + h * {_literal(tab.d[st])} * fx[i]" if tab.d[st] != 0.0 else ""
        lines.append(f"        K[{st}, i] = ftmp[i] + ({terms}) * hinv{dterm}  # noqa: E501")
        lines.append(f"    solve_stage(e, piv, n_jac, jac, fac, K[{st}])")
    return lines


def generate_stages() -> str:
    """The source of :mod:`airspring.numerics._stages`: one function per method, its coefficients as literals."""
    out = [
        '"""GENERATED by ``python -m airspring.numerics.tableaus`` from :mod:`airspring.numerics.tableaus`: do not edit.',
        "",
        "One function per Rosenbrock method: the stage equation of :mod:`airspring.numerics.rosenbrock`",
        "with the method's coefficients as literals (the solution is ``ytmp + K[-1]`` on return).",
        '"""',
        "from .._jit import compiled",
        "from .kernels import system_rhs",
        "from .linalg import solve_stage",
        "",
        '__all__ = ["stages_rodas4", "stages_rodas5p"]',
        "",
    ]
    for name, tab in (("rodas4", RODAS4), ("rodas5p", RODAS5P)):
        out += ["", *_stage_function(name, tab), ""]
    return "\n".join(out).rstrip() + "\n"


if __name__ == "__main__":
    STAGES.write_text(generate_stages())
    print(f"wrote {STAGES}")
