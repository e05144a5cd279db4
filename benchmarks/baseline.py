"""Plain scipy baseline for the n-chamber air spring air damper (LFD).

This is the "peer" a user would write by hand from the model document ``docs/model.md``:
a Python right-hand side, ``scipy.integrate.solve_ivp(method="LSODA")`` and Newton
shooting for the periodic steady state. It deliberately does **not** import the
``airspring`` package, so it can serve as an independent reference and as the
speed baseline the product has to beat.

States per chamber ``i``: mass ``m_i`` [kg] and internal energy
``U_i = m_i c_v T_i`` [J]; ``p_i = (kappa-1) U_i / V_i(z)``.

    dm_i/dt = sum_in mdot - sum_out mdot
    dU_i/dt = p_i A_i zdot + c_p (sum_in mdot T_up - sum_out mdot T_i)
              + h A_W,i (T_a - T_i)                      (dV_i/dt = -A_i zdot)
    F       = sum_i (p_i - p_a) A_T,i

Excitation ``z = a sin(2 pi f t)``. Characteristics are taken on the periodic
steady state (not "N cycles from rest").

Usage::

    python benchmarks/baseline.py                 # full Figure-6 sweep (3 x 41 points)
    python benchmarks/baseline.py --points 5      # 5 of the 41 frequencies per amplitude
    python benchmarks/baseline.py --amplitudes-mm 1 --frequencies 0.01 1 100
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

# --------------------------------------------------------------------------------------
# configuration (TOML with unit strings, parsed by hand)
# --------------------------------------------------------------------------------------

# unit -> (factor, offset): SI = value * factor + offset
_UNITS = {
    "": (1.0, 0.0),
    "1": (1.0, 0.0),
    # pressure
    "Pa": (1.0, 0.0),
    "kPa": (1e3, 0.0),
    "MPa": (1e6, 0.0),
    "bar": (1e5, 0.0),
    "mbar": (1e2, 0.0),
    # volume
    "m^3": (1.0, 0.0),
    "L": (1e-3, 0.0),
    "l": (1e-3, 0.0),
    "dm^3": (1e-3, 0.0),
    "cm^3": (1e-6, 0.0),
    "mL": (1e-6, 0.0),
    # area
    "m^2": (1.0, 0.0),
    "dm^2": (1e-2, 0.0),
    "cm^2": (1e-4, 0.0),
    "mm^2": (1e-6, 0.0),
    # temperature
    "K": (1.0, 0.0),
    "degC": (1.0, 273.15),
    # heat transfer coefficient, gas constant
    "W/(m^2*K)": (1.0, 0.0),
    "J/(kg*K)": (1.0, 0.0),
}


def _q(value) -> float:
    """Convert ``"9 bar"``-style strings (or bare numbers) to SI floats."""
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise TypeError(f"expected a quantity string or number, got {value!r}")
    text = value.strip()
    parts = text.split(None, 1)
    number = float(parts[0])
    unit = parts[1].replace(" ", "") if len(parts) > 1 else ""
    if unit not in _UNITS:
        raise ValueError(f"unknown unit {unit!r} in {value!r}")
    factor, offset = _UNITS[unit]
    return number * factor + offset


def load_config(config_path) -> dict:
    """Read the LFD TOML and return SI parameters (constant areas only)."""
    with open(config_path, "rb") as fh:
        raw = tomllib.load(fh)

    gas = raw.get("gas", {})
    kappa = _q(gas.get("kappa", 1.4))
    R = _q(gas.get("gas_constant", 287.05))
    ambient = raw.get("ambient", {})
    p_a = _q(ambient.get("pressure", "1 bar"))
    T_a = _q(ambient.get("temperature", "20 degC"))
    init = raw.get("initial", {})
    p0 = _q(init["pressure"])
    T0 = _q(init.get("temperature", ambient.get("temperature", "20 degC")))
    h = _q(raw.get("heat_transfer", {}).get("coefficient", 0.0))

    names, V0, A, AT, AW = [], [], [], [], []
    for ch in raw["chamber"]:
        names.append(ch["name"])
        V0.append(_q(ch["volume"]))
        for key in ("displacement_area", "bearing_area"):
            if not isinstance(ch[key], (str, int, float)):
                raise NotImplementedError("baseline supports constant areas only")
        A.append(_q(ch["displacement_area"]))
        AT.append(_q(ch["bearing_area"]))
        AW.append(_q(ch.get("wall_area", 0.0)))

    valves = []
    for v in raw.get("valve", []):
        kind = v.get("kind", "orifice")
        if kind != "orifice":
            raise NotImplementedError(f"baseline supports orifice valves only, not {kind!r}")
        i, j = (names.index(n) for n in v["between"])
        valves.append(
            dict(
                i=i,
                j=j,
                area=_q(v["area"]),
                alpha=_q(v.get("discharge_coefficient", 1.0)),
                pi_lam=_q(v.get("laminar_pressure_ratio", 0.999)),
            )
        )

    return dict(
        kappa=kappa,
        R=R,
        p_a=p_a,
        T_a=T_a,
        p0=p0,
        T0=T0,
        h=h,
        names=names,
        V0=V0,
        A=A,
        AT=AT,
        AW=AW,
        valves=valves,
    )


# --------------------------------------------------------------------------------------
# model
# --------------------------------------------------------------------------------------


def make_rhs(cfg: dict, amplitude: float, frequency: float):
    """Return ``rhs(t, y)`` for states ``y = [m_1..m_n, U_1..U_n]``."""
    kappa = cfg["kappa"]
    R = cfg["R"]
    cv = R / (kappa - 1.0)
    cp = kappa * R / (kappa - 1.0)
    T_a = cfg["T_a"]
    h = cfg["h"]
    V0 = list(cfg["V0"])
    A = list(cfg["A"])
    hAW = [h * aw for aw in cfg["AW"]]
    n = len(V0)
    omega = 2.0 * math.pi * frequency
    a = amplitude

    pi_star = (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))
    e1 = 2.0 / kappa
    e2 = (kappa + 1.0) / kappa
    kk = kappa / (kappa - 1.0)

    def psi_isentropic(pi):
        return math.sqrt(kk * (pi**e1 - pi**e2))

    psi_star = psi_isentropic(pi_star)
    # per valve: (i, j, alpha*A_b*sqrt(2/R), pi_lam, psi(pi_lam)/(1-pi_lam))
    valves = []
    for v in cfg["valves"]:
        pl = v["pi_lam"]
        valves.append(
            (v["i"], v["j"], v["alpha"] * v["area"] * math.sqrt(2.0 / R), pl, psi_isentropic(pl) / (1.0 - pl))
        )

    km1 = kappa - 1.0

    def rhs(t, y):
        s, c = math.sin(omega * t), math.cos(omega * t)
        z = a * s
        zdot = a * omega * c
        m = y[:n]
        U = y[n:]
        p = [0.0] * n
        T = [0.0] * n
        for k in range(n):
            p[k] = km1 * U[k] / (V0[k] - A[k] * z)
            T[k] = U[k] / (m[k] * cv)
        dm = [0.0] * n
        dU = [p[k] * A[k] * zdot + hAW[k] * (T_a - T[k]) for k in range(n)]
        for i, j, cA, pl, slope_lam in valves:
            if p[i] >= p[j]:
                u, d = i, j
            else:
                u, d = j, i
            pu = p[u]
            pi = p[d] / pu
            if pi >= pl:
                psi = slope_lam * (1.0 - pi)
            elif pi > pi_star:
                psi = math.sqrt(kk * (pi**e1 - pi**e2))
            else:
                psi = psi_star
            Tu = T[u]
            mdot = cA * pu / math.sqrt(Tu) * psi
            dm[u] -= mdot
            dm[d] += mdot
            H = cp * mdot * Tu
            dU[u] -= H
            dU[d] += H
        return dm + dU

    def force(t, y):
        """Gas force for arrays ``t`` (N,) and ``y`` (2n, N)."""
        z = a * np.sin(omega * np.asarray(t))
        F = np.zeros_like(z)
        for k in range(n):
            pk = km1 * y[n + k] / (V0[k] - A[k] * z)
            F += (pk - cfg["p_a"]) * cfg["AT"][k]
        return F

    return rhs, force


def _state_scales(cfg: dict) -> tuple[np.ndarray, np.ndarray]:
    """Initial state at z = 0 (p0, T0 everywhere) and the per-component scales."""
    kappa, R, p0, T0 = cfg["kappa"], cfg["R"], cfg["p0"], cfg["T0"]
    cv = R / (kappa - 1.0)
    m0 = np.array([p0 * V / (R * T0) for V in cfg["V0"]])
    U0 = m0 * cv * T0
    y0 = np.concatenate([m0, U0])
    return y0, np.abs(y0)


# --------------------------------------------------------------------------------------
# periodic steady state and characteristics
# --------------------------------------------------------------------------------------


def run_point(
    config_path,
    amplitude_m: float,
    frequency_hz: float,
    rtol: float = 1e-10,
    atol=None,
    atol_scale: float | None = None,
    warmup_cycles: int = 3,
    max_newton: int = 12,
    tol: float = 1e-9,
    samples: int = 200,
    fd_eps: float | None = None,
    cfg: dict | None = None,
) -> dict:
    """Periodic steady state of the LFD under ``z = a sin(2 pi f t)``.

    ``atol`` (array, one absolute tolerance per state, kg and J) defaults to
    ``atol_scale * [m0_1..m0_n, U0_1..U0_n]`` with ``atol_scale = rtol / 100``
    (1e-12 at the default rtol 1e-10). ``fd_eps`` is the relative
    finite-difference step for the monodromy matrix (default ``sqrt(rtol)``).
    Returns a dict with ``cdyn_n_per_mm`` (extrema of the ``samples`` uniform
    samples), ``cdyn_refined_n_per_mm`` (extrema refined on the dense output),
    ``wd_j``, ``loss_angle_deg``, ``converged``, ``residual`` (max relative
    shooting residual), ``seconds``, ``wd_heat_j`` (heat to the walls plus the change of
    internal energy over the recorded period, equal to ``wd_j``: a self-check) and some counters.
    """
    t_start = time.perf_counter()
    if cfg is None:
        cfg = load_config(config_path)
    n = len(cfg["V0"])
    rhs, force = make_rhs(cfg, amplitude_m, frequency_hz)
    y_rest, scale = _state_scales(cfg)
    if atol is None:
        if atol_scale is None:
            atol_scale = 1e-2 * rtol
        atol = atol_scale * scale
    atol = np.broadcast_to(np.asarray(atol, dtype=float), scale.shape).copy()
    period = 1.0 / frequency_hz
    omega = 2.0 * math.pi * frequency_hz
    if fd_eps is None:
        fd_eps = math.sqrt(rtol)
    mass_total = float(np.sum(y_rest[:n]))
    n_periods = 0

    def one_period(y0, dense=False):
        nonlocal n_periods
        n_periods += 1
        sol = solve_ivp(rhs, (0.0, period), y0, method="LSODA", rtol=rtol, atol=atol, dense_output=dense)
        if sol.status != 0:
            raise RuntimeError(f"integration failed: {sol.message}")
        return sol if dense else sol.y[:, -1]

    # warm-up from rest (p0, T0 at z = 0; the excitation starts at z = 0)
    y = y_rest.copy()
    for _ in range(warmup_cycles):
        y = one_period(y)

    def residual_of(y0):
        y1 = one_period(y0)
        return y1, y1 - y0

    y1, r = residual_of(y)
    res = float(np.max(np.abs(r) / scale))
    iterations = 0
    converged = res < tol
    while not converged and iterations < max_newton:
        iterations += 1
        # monodromy matrix by forward finite differences
        J = np.empty((2 * n, 2 * n))
        for k in range(2 * n):
            dy = fd_eps * scale[k]
            yp = y.copy()
            yp[k] += dy
            J[:, k] = (one_period(yp) - y1) / dy
        M = J - np.eye(2 * n)
        b = -r.copy()
        # total mass is conserved by the flow: the mass rows of M sum to zero;
        # replace the last mass row by the constraint sum(m) = mass_total
        M[n - 1, :] = 0.0
        M[n - 1, :n] = 1.0
        b[n - 1] = mass_total - float(np.sum(y[:n]))
        # equilibrate rows/columns (kg vs J) before solving
        D = scale
        step = np.linalg.solve(M * D[None, :] / D[:, None], b / D) * D
        lam = 1.0
        while True:
            y_try = y + lam * step
            y1_try, r_try = residual_of(y_try)
            res_try = float(np.max(np.abs(r_try) / scale))
            if res_try < res or lam < 1.0 / 32.0:
                break
            lam *= 0.5  # backtracking: the residual grew
        y, y1, r, res = y_try, y1_try, r_try, res_try
        converged = res < tol

    # one recorded period with dense output
    sol = one_period(y, dense=True)
    t = np.arange(samples) * (period / samples)
    Y = sol.sol(t)
    F = force(t, Y)
    zdot = amplitude_m * omega * np.cos(omega * t)
    Fmax, Fmin = float(F.max()), float(F.min())
    cdyn = (Fmax - Fmin) / (2.0 * amplitude_m)
    wd = float(np.sum(F * zdot) * (period / samples))
    # first harmonics (z = a sin wt has coefficient -i a)
    e = np.exp(-1j * omega * t)
    F1 = 2.0 / samples * np.sum(F * e)
    z1 = 2.0 / samples * np.sum(amplitude_m * np.sin(omega * t) * e)
    delta = math.degrees(float(np.angle(F1 / z1)))

    # extrema refined on the dense output (golden section around the sample extremum)
    def refine(sign, k):
        lo, hi = t[k] - period / samples, t[k] + period / samples
        g = (math.sqrt(5.0) - 1.0) / 2.0

        def f(tt):
            tt = np.atleast_1d(tt % period)
            return sign * float(force(tt, sol.sol(tt))[0])

        x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
        f1, f2 = f(x1), f(x2)
        for _ in range(60):
            if f1 > f2:
                hi, x2, f2 = x2, x1, f1
                x1 = hi - g * (hi - lo)
                f1 = f(x1)
            else:
                lo, x1, f1 = x1, x2, f2
                x2 = lo + g * (hi - lo)
                f2 = f(x2)
        return sign * max(f1, f2, sign * F[k])

    Fmax_r = refine(1.0, int(np.argmax(F)))
    Fmin_r = refine(-1.0, int(np.argmin(F)))
    cdyn_r = (Fmax_r - Fmin_r) / (2.0 * amplitude_m)

    # energy balance check (constant areas): over the recorded period the work done
    # equals the heat the walls carry away plus the change of the total internal
    # energy (zero on an exactly periodic state; it matters because W_d is only
    # ~1e-5 of U at slow excitation, i.e. comparable to the shooting tolerance):
    # W_d = oint sum_i h A_W,i (T_i - T_a) dt + [sum_i U_i]_0^T
    Tgas = Y[n:] / (Y[:n] * (cfg["R"] / (cfg["kappa"] - 1.0)))
    hAW = cfg["h"] * np.asarray(cfg["AW"], dtype=float)
    q_wall = float(np.sum(hAW[:, None] * (Tgas - cfg["T_a"])) * (period / samples))
    q_wall += float(np.sum(sol.y[n:, -1]) - np.sum(y[n:]))
    return dict(
        amplitude_m=float(amplitude_m),
        frequency_hz=float(frequency_hz),
        cdyn_n_per_mm=cdyn * 1e-3,
        cdyn_refined_n_per_mm=cdyn_r * 1e-3,
        wd_j=wd,
        loss_angle_deg=delta,
        converged=bool(converged),
        residual=res,
        newton_iterations=iterations,
        periods_integrated=n_periods,
        wd_heat_j=q_wall,
        mean_temperature_k=float(np.mean(Tgas)),
        rtol=rtol,
        seconds=time.perf_counter() - t_start,
    )


def run_sweep(config_path, amplitudes_m, frequencies_hz, **kwargs) -> list[dict]:
    """``run_point`` for every amplitude x frequency (amplitude-major order)."""
    cfg = load_config(config_path)
    out = []
    for a in amplitudes_m:
        for f in frequencies_hz:
            out.append(run_point(config_path, a, f, cfg=cfg, **kwargs))
    return out


# --------------------------------------------------------------------------------------
# command line
# --------------------------------------------------------------------------------------


def default_config() -> Path:
    here = Path(__file__).resolve().parent
    cand = here.parent / "examples" / "lfd_2chamber.toml"
    if cand.exists():
        return cand
    raise FileNotFoundError("reference config lfd_2chamber.toml not found; use --config")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", type=Path, default=None)
    ap.add_argument("--amplitudes-mm", type=float, nargs="+", default=[1.0, 2.0, 3.0])
    ap.add_argument(
        "--frequencies",
        type=float,
        nargs="+",
        default=None,
        help="explicit frequencies [Hz] (default: 41 log-spaced 0.01-100 Hz)",
    )
    ap.add_argument(
        "--points", type=int, default=None, help="use N of the 41 sweep frequencies (evenly spread, ends included)"
    )
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--atol-scale", type=float, default=None, help="atol = ATOL_SCALE * state scale (default rtol/100)")
    args = ap.parse_args(argv)

    config = args.config or default_config()
    if args.frequencies is not None:
        freqs = np.asarray(args.frequencies, dtype=float)
    else:
        freqs = np.logspace(-2, 2, 41)
        if args.points is not None:
            idx = np.unique(np.round(np.linspace(0, 40, max(1, args.points))).astype(int))
            freqs = freqs[idx]
    amps = [a * 1e-3 for a in args.amplitudes_mm]

    print(
        f"# baseline (scipy LSODA, Python RHS), config {config}, rtol={args.rtol:g}, "
        f"atol_scale={args.atol_scale if args.atol_scale is not None else args.rtol / 100:g}"
    )
    print(
        f"{'a[mm]':>6} {'f[Hz]':>10} {'c_dyn[N/mm]':>12} {'W_d[J]':>12} "
        f"{'delta[deg]':>10} {'conv':>5} {'resid':>9} {'it':>3} {'s':>7}"
    )
    t0 = time.perf_counter()
    cfg = load_config(config)
    for a in amps:
        for f in freqs:
            r = run_point(config, a, f, rtol=args.rtol, atol_scale=args.atol_scale, cfg=cfg)
            print(
                f"{a * 1e3:6.2f} {f:10.4g} {r['cdyn_n_per_mm']:12.6f} {r['wd_j']:12.6e} "
                f"{r['loss_angle_deg']:10.5f} {str(r['converged']):>5} "
                f"{r['residual']:9.1e} {r['newton_iterations']:3d} {r['seconds']:7.2f}",
                flush=True,
            )
    total = time.perf_counter() - t0
    npts = len(amps) * len(freqs)
    print(f"# total wall time {total:.1f} s for {npts} points ({total / npts:.2f} s/point)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
