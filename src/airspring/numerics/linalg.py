"""Small dense linear algebra for the compiled integrator (LU with partial pivoting, in place).

The integrator's matrix :math:`E = I/(h\\gamma) - J` is block lower triangular: the quadrature
states (the last ones) enter no right-hand side, so their Jacobian columns are zero. Only the
leading ``m x m`` block is factored; the quadrature rows are solved by substitution.
"""
from .._jit import compiled

__all__ = ["lu_factor", "lu_solve", "solve_stage"]


@compiled
def lu_factor(a, piv, m):
    """Factor ``a[:m, :m]`` in place (Doolittle, partial pivoting); returns False if singular."""
    for k in range(m):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, m):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(m):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        inv = 1.0 / a[k, k]
        for i in range(k + 1, m):
            a[i, k] *= inv
            f = a[i, k]
            if f != 0.0:
                for j in range(k + 1, m):
                    a[i, j] -= f * a[k, j]
    return True


@compiled(inline="always")
def lu_solve(a, piv, b, m):
    """Solve ``a[:m, :m] x = b[:m]`` in place in ``b`` with the factors of :func:`lu_factor`."""
    for k in range(m):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(m):
        s = b[i]
        for j in range(i):
            s -= a[i, j] * b[j]
        b[i] = s
    for i in range(m - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, m):
            s -= a[i, j] * b[j]
        b[i] = s / a[i, i]


@compiled
def solve_stage(a, piv, m, jac, fac, b):
    r"""Solve :math:`(\mathrm{fac}\,I - J)\,k = b` in place, with ``a`` the factored leading block.

    Rows ``i >= m`` (quadratures, zero Jacobian columns): :math:`k_i = (b_i + \sum_{j<m} J_{ij} k_j)/\mathrm{fac}`.
    """
    lu_solve(a, piv, b, m)
    for i in range(m, len(b)):
        s = b[i]
        for j in range(m):
            s += jac[i, j] * b[j]
        b[i] = s / fac
