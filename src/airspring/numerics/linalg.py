"""Small dense linear algebra for the compiled integrator (LU with partial pivoting, in place).

The integrator's matrix :math:`E = I/(h\\gamma) - J` is block lower triangular: the quadrature
states (the last ones) enter no right-hand side, so their Jacobian columns are zero. Only the
leading ``m x m`` block is factored; the quadrature rows are solved by substitution.
"""

from .._jit import compiled

__all__ = ["lu_factor", "lu_solve", "solve_stage", "propagate_variational"]


@compiled
def lu_factor(a, piv, m):
    """Factor ``a[:m, :m]`` in place (Doolittle, partial pivoting); returns False if singular.

    The diagonal holds the reciprocals :math:`1/u_{ii}` of U's diagonal, so that the solves
    multiply instead of divide (a division on the back substitution's critical path costs several
    multiplications).
    """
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
        a[k, k] = inv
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
        b[i] = s * a[i, i]


@compiled
def solve_stage(a, piv, m, jac, fac, b):
    r"""Solve :math:`(\mathrm{fac}\,I - J)\,k = b` in place, with ``a`` the factored leading block.

    Rows ``i >= m`` (quadratures, zero Jacobian columns): :math:`k_i = (b_i + \sum_{j<m} J_{ij} k_j)/\mathrm{fac}`.
    """
    lu_solve(a, piv, b, m)
    inv = 1.0 / fac
    for i in range(m, len(b)):
        s = b[i]
        for j in range(m):
            s += jac[i, j] * b[j]
        b[i] = s * inv


#: the diagonal coefficient of the two-stage L-stable Rosenbrock/SDIRK method (Alexander 1977)
VARIATIONAL_GAMMA = 1.0 - 0.5**0.5


@compiled(inline="always")
def _lu_solve_rows(a, piv, x, m):
    """Solve ``a[:m, :m] X = x`` in place for all columns of ``x`` at once (row operations, contiguous inner loops)."""
    nc = x.shape[1]
    for k in range(m):
        p = piv[k]
        if p != k:
            for j in range(nc):
                x[k, j], x[p, j] = x[p, j], x[k, j]
    for i in range(m):
        for k in range(i):
            c = a[i, k]
            if c != 0.0:
                for j in range(nc):
                    x[i, j] -= c * x[k, j]
    for i in range(m - 1, -1, -1):
        for k in range(i + 1, m):
            c = a[i, k]
            if c != 0.0:
                for j in range(nc):
                    x[i, j] -= c * x[k, j]
        inv = a[i, i]  # the reciprocal (lu_factor)
        for j in range(nc):
            x[i, j] *= inv


@compiled
def propagate_variational(jac, h, mono, a, piv, work):
    r"""One step of the variational equation :math:`\dot M = J M`, in place: :math:`M \leftarrow R(hJ) M`.

    :math:`R(z) = (1 + (1 - 2\gamma) z)/(1 - \gamma z)^2`, :math:`\gamma = 1 - 1/\sqrt 2`: the
    stability function of the two-stage, second-order, L-stable SDIRK method -- stiff modes (a
    valve's laminar region) are damped as in the integration itself, and the lightly damped
    body and wheel modes lose only :math:`O((\omega h)^4)` of amplitude per step. ``jac`` is the
    Jacobian the integrator formed for the step (``m x m`` leading block, ``m = mono.shape[0]``:
    the dynamic states). Accumulated over a period, ``mono`` becomes the monodromy matrix
    :math:`\partial\Phi/\partial x` to first order in the step (the Jacobian is frozen over each
    step) -- enough for a Newton iteration, at one small LU per step. ``a`` and ``work``
    (``m x m``) and ``piv`` (``m``) are work arrays. Returns False where :math:`I - \gamma hJ` is
    singular (``mono`` unchanged).
    """
    m = mono.shape[0]
    g = VARIATIONAL_GAMMA * h
    b = (1.0 - 2.0 * VARIATIONAL_GAMMA) * h
    for i in range(m):
        for j in range(m):
            a[i, j] = -g * jac[i, j]
            work[i, j] = mono[i, j]
        a[i, i] += 1.0
    if not lu_factor(a, piv, m):
        return False
    for i in range(m):  # work = (I + b J) M
        for k in range(m):
            c = b * jac[i, k]
            if c != 0.0:
                for j in range(m):
                    work[i, j] += c * mono[k, j]
    _lu_solve_rows(a, piv, work, m)
    _lu_solve_rows(a, piv, work, m)
    for i in range(m):
        for j in range(m):
            mono[i, j] = work[i, j]
    return True
