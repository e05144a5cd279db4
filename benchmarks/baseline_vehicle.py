"""Plain scipy peer of the quarter car with an LFD (the speed baseline of ``airspring vehicle``).

What a chassis engineer would write by hand from docs/model.md and the task: a Python right-hand
side, ``scipy.integrate.solve_ivp(method="LSODA")``, Newton shooting (finite-difference
monodromy matrix) for the periodic steady state under a harmonic road, and a ride over a
sampled road (cubic spline). It does **not** import ``airspring``; the LFD configuration is
read by ``benchmarks/baseline.py`` (its hand-written TOML reader), extended by the
``[vehicle]`` table and the bellows elements a quarter car needs (``spring``, ``damper``,
``maxwell``; friction elements are not supported by a smooth ODE solver and are refused).

States: per chamber mass ``m_i`` [kg] and internal energy ``U_i`` [J] (as in baseline.py),
then body ``x_b, v_b`` and wheel ``x_w, v_w`` [m, m/s] from static equilibrium (upward
positive), then one force per Maxwell branch [N]. Compression ``z = x_w - x_b``.

    M dv_b/dt = F(z, zdot) - M g
    m dv_w/dt = F_t - F(z, zdot) - m g
    F_t = max(0, (M + m) g + k_t (u - x_w) + c_t (udot - v_w))
    F   = sum_i (p_i - p_a) A_T,i + k_s z + c zdot + sum_k q_k (+ elastic part)

Without a pressure in ``[initial]`` the LFD is levelled: p_0 = p_a + M g / sum A_T,i.

A ``[control]`` table (``skyhook`` or ``groundhook``) drives one orifice valve's area ``A`` [m^2], one more
state after the Maxwell forces: ``dA/dt = (A_cmd - A) / tau``, ``A_cmd`` the on area while the switching
signal is positive (skyhook ``v_b (v_b - v_w)``, groundhook ``-v_w (v_b - v_w)``), else the off area; the ride
starts at the off area. The switches are left to LSODA's step control (no event location).

Usage::

    python benchmarks/baseline_vehicle.py response --config examples/quarter_car.toml
    python benchmarks/baseline_vehicle.py ride --config examples/quarter_car.toml --seconds 15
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

sys.path.insert(0, str(Path(__file__).resolve().parent))
import baseline as _lfd  # noqa: E402  (the LFD peer: its TOML reader)

_lfd._UNITS.update(
    {
        "kg": (1.0, 0.0),
        "g": (1e-3, 0.0),
        "N/m": (1.0, 0.0),
        "kN/m": (1e3, 0.0),
        "N/mm": (1e3, 0.0),
        "N*s/m": (1.0, 0.0),
        "Ns/m": (1.0, 0.0),
        "kN*s/m": (1e3, 0.0),
        "m/s^2": (1.0, 0.0),
        "s": (1.0, 0.0),
        "ms": (1e-3, 0.0),
        "N": (1.0, 0.0),
    }
)
_q = _lfd._q
G_STANDARD = 9.80665


def load_config(path) -> dict:
    """The LFD parameters of baseline.py plus the vehicle and the bellows elements (SI)."""
    with open(path, "rb") as fh:
        raw = tomllib.load(fh)
    veh = raw["vehicle"]
    vehicle = dict(
        M=_q(veh["body_mass"]),
        m=_q(veh["wheel_mass"]),
        kt=_q(veh["tire_stiffness"]),
        ct=_q(veh.get("tire_damping", 0.0)),
        g=_q(veh.get("gravity", G_STANDARD)),
    )
    cfg = load_lfd({k: v for k, v in raw.items() if k != "control"}, vehicle["M"] * vehicle["g"])
    cfg.update(vehicle)
    cfg["control"] = _control(raw.get("control"))
    return cfg


#: the switching signal of each controller kind the peer knows, from (v_b, v_w) [m/s]
SIGNALS = {"skyhook": lambda vb, vw: vb * (vb - vw), "groundhook": lambda vb, vw: -vw * (vb - vw)}


def _control(table):
    """The ``[control]`` table (SI) or None."""
    if table is None:
        return None
    if table["kind"] not in SIGNALS:
        raise NotImplementedError(f"the peer has no {table['kind']!r} controller (skyhook, groundhook)")
    return dict(
        kind=table["kind"],
        valve=int(table["valve"]),
        on=_q(table["on_area"]),
        off=_q(table["off_area"]),
        tau=_q(table["time_constant"]),
    )


def load_lfd(raw: dict, load: float) -> dict:
    """The LFD of the parsed TOML ``raw`` (SI), levelled on the static ``load`` [N] without an initial pressure.

    baseline.py's reader plus the bellows elements; ``levelled`` says whether p_0 was set here:
    p_0 = p_a + load / sum A_T,i.
    """
    raw = dict(raw, initial=dict(raw.get("initial", {})))
    init = raw["initial"]
    levelled = "pressure" not in init
    if levelled:
        if "load" in init:
            raise NotImplementedError("the peer levels the LFD on the body only (no [initial] load)")
        AT = sum(_q(ch["bearing_area"]) for ch in raw["chamber"])
        p_a = _q(raw.get("ambient", {}).get("pressure", "1 bar"))
        init["pressure"] = f"{p_a + load / AT} Pa"
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:  # baseline.load_config reads a file: the levelled table
        levelled_path = Path(tmp) / "lfd.toml"
        levelled_path.write_text(_toml_dump(raw))
        cfg = _lfd.load_config(levelled_path)
    cfg["levelled"] = levelled
    spring, damping, maxwell_c, maxwell_tau = 0.0, 0.0, [], []
    elements = list(raw.get("element", []))
    for kind, table in raw.get("bellows", {}).items():
        elements.append({"kind": kind, **table})
    for el in elements:
        kind = el["kind"]
        if kind == "spring":
            spring += _q(el["stiffness"])
        elif kind == "damper":
            if el.get("velocity"):
                raise NotImplementedError("the peer supports linear dampers only")
            damping += _q(el.get("damping", 0.0))
        elif kind == "maxwell":
            cs = el["stiffness"] if isinstance(el["stiffness"], list) else [el["stiffness"]]
            ts = el["relaxation_time"] if isinstance(el["relaxation_time"], list) else [el["relaxation_time"]]
            maxwell_c += [_q(c) for c in cs]
            maxwell_tau += [_q(t) for t in ts]
            spring += _q(el.get("elastic_stiffness", 0.0))
        else:
            raise NotImplementedError(f"the peer has no {kind!r} element (smooth ODE elements only)")
    cfg.update(spring=spring, damping=damping, maxwell_c=maxwell_c, maxwell_tau=maxwell_tau)
    return cfg


def _toml_dump(data: dict, prefix: str = "") -> str:
    """A minimal TOML writer for the LFD tables baseline.py reads (strings, numbers, arrays of tables)."""

    def val(v):
        if isinstance(v, str):
            return '"' + v.replace('"', '\\"') + '"'
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)

    lines, tables = [], []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append((k, v, False))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            tables.append((k, v, True))
        else:
            lines.append(f"{k} = {val(v)}")
    for k, v, many in tables:
        for t in v if many else [v]:
            lines.append(f"[[{k}]]" if many else f"[{k}]")
            lines += [f"{kk} = {val(vv)}" for kk, vv in t.items() if not isinstance(vv, dict)]
    return "\n".join(lines) + "\n"


def make_strut(cfg: dict, ig: int = 0, iq: int | None = None, ia: int | None = None):
    """One LFD as a strut of a vehicle: ``force(y, z, zdot)`` and ``derivs(y, z, zdot, p)``.

    Its chamber states ``m_1..m_n, U_1..U_n`` are ``y[ig:ig + 2n]``, its Maxwell branch forces
    ``y[iq:iq + nq]`` (default right after the chambers). ``force`` returns the strut force
    F(z, zdot) [N] (gas + bellows) and the pressures [Pa]; ``derivs`` the time derivatives of the
    chamber states and of the branch forces (two lists) at compression ``z`` [m] and rate ``zdot`` [m/s].
    With ``ia``, the controlled valve's area [m^2] is ``y[ia]`` (``cfg["control"]``), not its configured one.
    """
    kappa, R = cfg["kappa"], cfg["R"]
    cv, cp = R / (kappa - 1.0), kappa * R / (kappa - 1.0)
    km1 = kappa - 1.0
    T_a, p_a = cfg["T_a"], cfg["p_a"]
    V0, A, AT = list(cfg["V0"]), list(cfg["A"]), list(cfg["AT"])
    hAW = [cfg["h"] * aw for aw in cfg["AW"]]
    n = len(V0)
    ks, cd = cfg["spring"], cfg["damping"]
    mc, mt = list(cfg["maxwell_c"]), list(cfg["maxwell_tau"])
    nq = len(mc)
    iq = ig + 2 * n if iq is None else iq
    pi_star = (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))
    e1, e2, kk = 2.0 / kappa, (kappa + 1.0) / kappa, kappa / (kappa - 1.0)
    psi_star = math.sqrt(kk * (pi_star**e1 - pi_star**e2))
    valves = [
        (
            v["i"],
            v["j"],
            v["alpha"] * v["area"] * math.sqrt(2.0 / R),
            v["pi_lam"],
            math.sqrt(kk * (v["pi_lam"] ** e1 - v["pi_lam"] ** e2)) / (1.0 - v["pi_lam"]),
        )
        for v in cfg["valves"]
    ]
    ctrl = cfg.get("control")
    kv = ctrl["valve"] if ctrl is not None and ia is not None else -1
    per_area = cfg["valves"][kv]["alpha"] * math.sqrt(2.0 / R) if kv >= 0 else 0.0
    iU = ig + n

    def force(y, z, zdot):
        p = [km1 * y[iU + k] / (V0[k] - A[k] * z) for k in range(n)]
        F = sum((p[k] - p_a) * AT[k] for k in range(n)) + ks * z + cd * zdot
        for k in range(nq):
            F += y[iq + k]
        return F, p

    def derivs(y, z, zdot, p):
        T = [y[iU + k] / (y[ig + k] * cv) for k in range(n)]
        dm = [0.0] * n
        dU = [p[k] * A[k] * zdot + hAW[k] * (T_a - T[k]) for k in range(n)]
        for k, (i, j, cA, pl, slope) in enumerate(valves):
            if k == kv:
                cA = per_area * y[ia]
            u_, d_ = (i, j) if p[i] >= p[j] else (j, i)
            r = p[d_] / p[u_]
            psi = slope * (1.0 - r) if r >= pl else (math.sqrt(kk * (r**e1 - r**e2)) if r > pi_star else psi_star)
            mdot = cA * p[u_] / math.sqrt(T[u_]) * psi
            dm[u_] -= mdot
            dm[d_] += mdot
            H = cp * mdot * T[u_]
            dU[u_] -= H
            dU[d_] += H
        return dm + dU, [mc[k] * zdot - y[iq + k] / mt[k] for k in range(nq)]

    return force, derivs


def make_rhs(cfg: dict, road):
    """``rhs(t, y)`` and ``outputs(t, y)``; ``road(t) -> (u, udot)``."""
    n = len(cfg["V0"])
    M, m, kt, ct, g = cfg["M"], cfg["m"], cfg["kt"], cfg["ct"], cfg["g"]
    W = (M + m) * g
    ib = 2 * n
    ctrl = cfg.get("control")
    ia = ib + 4 + len(cfg["maxwell_c"]) if ctrl is not None else None
    lfd, strut_derivs = make_strut(cfg, 0, ib + 4, ia)

    def rhs(t, y):
        xb, vb, xw, vw = y[ib], y[ib + 1], y[ib + 2], y[ib + 3]
        z, zdot = xw - xb, vw - vb
        u, udot = road(t)
        F, p = lfd(y, z, zdot)
        dgas, dq = strut_derivs(y, z, zdot, p)
        ft = W + kt * (u - xw) + ct * (udot - vw)
        ft = ft if ft > 0.0 else 0.0
        out = dgas + [vb, F / M - g, vw, (ft - F) / m - g] + dq
        if ctrl is not None:
            command = ctrl["on"] if SIGNALS[ctrl["kind"]](vb, vw) > 0.0 else ctrl["off"]
            out.append((command - y[ia]) / ctrl["tau"])
        return out

    def outputs(t, Y):
        """Body accel [m/s^2], tire force [N], stroke [m], body, wheel [m], road [m] at times t."""
        cols = []
        for k, tk in enumerate(np.atleast_1d(t)):
            y = Y[:, k]
            xb, vb, xw, vw = y[ib], y[ib + 1], y[ib + 2], y[ib + 3]
            u, udot = road(tk)
            F, _ = lfd(y, xw - xb, vw - vb)
            ft = max(0.0, W + kt * (u - xw) + ct * (udot - vw))
            cols.append((F / M - g, ft, xw - xb, xb, xw, u))
        return np.array(cols).T

    return rhs, outputs


def rest_state(cfg: dict) -> tuple[np.ndarray, np.ndarray]:
    """Static equilibrium (levelled: z = 0, all chambers at p_0, T_0) and the state scales."""
    if not cfg["levelled"]:
        raise NotImplementedError("the peer runs levelled LFDs only (no pressure in [initial])")
    y_gas, s_gas = _lfd._state_scales(cfg)
    nq = len(cfg["maxwell_c"])
    y = np.concatenate([y_gas, np.zeros(4 + nq)])
    s = np.concatenate([s_gas, [1e-3, 1e-2, 1e-3, 1e-2], np.full(nq, 10.0)])
    ctrl = cfg.get("control")
    if ctrl is not None:  # the controlled area, from the off area
        y, s = np.append(y, ctrl["off"]), np.append(s, max(ctrl["on"], ctrl["off"]))
    return y, s


def newton_shooting(period, y, scale, mass_rows, rtol, tol, warmup, max_newton):
    """Newton shooting for ``period(y) = y`` from ``y`` after ``warmup`` periods: ``(y, residual, iterations)``.

    Forward-difference monodromy matrix (step ``sqrt(rtol)`` of the state ``scale``), residual relative
    to ``scale``, backtracking. ``mass_rows``: ``(first, count)`` of each LFD's chamber masses, whose
    sum the flow conserves: the last of those rows is replaced by that constraint.
    """
    for _ in range(warmup):
        y = period(y)
    masses = [float(np.sum(y[i : i + n])) for i, n in mass_rows]
    y1 = period(y)
    res = float(np.max(np.abs(y1 - y) / scale))
    it = 0
    while res > tol and it < max_newton:
        it += 1
        J = np.empty((y.size, y.size))
        for k in range(y.size):
            yp = y.copy()
            yp[k] += math.sqrt(rtol) * scale[k]
            J[:, k] = (period(yp) - y1) / (math.sqrt(rtol) * scale[k])
        Mx = J - np.eye(y.size)
        b = -(y1 - y)
        for (i, n), mass in zip(mass_rows, masses):
            Mx[i + n - 1, :] = 0.0
            Mx[i + n - 1, i : i + n] = 1.0
            b[i + n - 1] = mass - float(np.sum(y[i : i + n]))
        step = np.linalg.solve(Mx * scale[None, :] / scale[:, None], b / scale) * scale
        lam = 1.0
        while True:  # backtracking: a step that fails to integrate or grows the residual is halved
            try:
                y_try = y + lam * step
                y1_try = period(y_try)
                res_try = float(np.max(np.abs(y1_try - y_try) / scale))
            except (RuntimeError, ValueError):
                res_try = math.inf
            if res_try < res or lam < 1.0 / 32.0:
                break
            lam *= 0.5
        if not math.isfinite(res_try):
            break
        y, y1, res = y_try, y1_try, res_try
    return y, res, it


def harmonic_point(cfg, amplitude, frequency, rtol=1e-8, tol=None, warmup=5, max_newton=15, samples=256):
    """Periodic steady state under u = a sin(2 pi f t): first-harmonic gains (dict).

    ``tol``: the shooting tolerance on the one-period residual relative to the state scales,
    default ``10 * rtol`` (the integration error bounds what the shooting can reach).
    """
    t0 = time.perf_counter()
    tol = 10 * rtol if tol is None else tol
    w = 2 * math.pi * frequency
    rhs, outputs = make_rhs(cfg, lambda t: (amplitude * math.sin(w * t), amplitude * w * math.cos(w * t)))
    y, scale = rest_state(cfg)
    n = len(cfg["V0"])
    atol = 1e-2 * rtol * scale
    T = 1.0 / frequency

    def period(y0, dense=False):
        sol = solve_ivp(rhs, (0.0, T), y0, method="LSODA", rtol=rtol, atol=atol, dense_output=dense)
        if sol.status != 0:
            raise RuntimeError(sol.message)
        return sol if dense else sol.y[:, -1]

    y, res, it = newton_shooting(period, y, scale, [(0, n)], rtol, tol, warmup, max_newton)
    sol = period(y, dense=True)
    t = np.arange(samples) * T / samples
    acc, ft, z, xb, xw, _ = outputs(t, sol.sol(t))
    e = 2.0 / samples * np.exp(-1j * w * t)
    amp = lambda x: float(abs(np.sum(x * e)))  # noqa: E731
    W = (cfg["M"] + cfg["m"]) * cfg["g"]
    return dict(
        road_amplitude_mm=amplitude * 1e3,
        frequency_hz=frequency,
        body_gain=amp(xb) / amplitude,
        wheel_gain=amp(xw) / amplitude,
        stroke_gain=amp(z) / amplitude,
        wheel_load_ratio=amp(ft) / W,
        body_accel_m_s2=amp(acc),
        converged=res <= tol,
        residual=res,
        newton=it,
        seconds=time.perf_counter() - t0,
    )


def response(cfg, amplitudes, frequencies, **kw) -> list[dict]:
    """``harmonic_point`` for every amplitude x frequency; a point that fails is ``converged=False``."""
    rows = []
    for a in amplitudes:
        for f in frequencies:
            try:
                rows.append(harmonic_point(cfg, a, f, **kw))
            except (RuntimeError, ValueError, np.linalg.LinAlgError) as exc:
                rows.append(dict(road_amplitude_mm=a * 1e3, frequency_hz=f, converged=False, error=str(exc)))
    return rows


def ride(cfg, time_s, road_m, rtol=1e-8, fs=500.0):
    """Ride from static equilibrium over the road ``u(t)`` (cubic spline of the samples).

    Returns ``(t, body_accel, tire_force, stroke, body, wheel, road)`` sampled at ``fs`` [Hz]
    and the wall time.
    """
    from scipy.interpolate import CubicSpline

    t0 = time.perf_counter()
    sp = CubicSpline(time_s, road_m)
    dsp = sp.derivative()
    t_end = float(time_s[-1])
    rhs, outputs = make_rhs(cfg, lambda t: (float(sp(t)), float(dsp(t))))
    t, Y = integrate_ride(rhs, *rest_state(cfg), t_end, rtol, fs)
    return (t, *outputs(t, Y)), time.perf_counter() - t0


def integrate_ride(rhs, y, scale, t_end, rtol, fs):
    """LSODA from ``y`` over [0, ``t_end``] (atol ``rtol / 100`` of ``scale``): the times at ``fs`` [Hz], the states."""
    t = np.arange(int(np.floor(t_end * fs + 1e-9)) + 1) / fs
    t = t[t <= t_end]
    sol = solve_ivp(rhs, (0.0, t_end), y, method="LSODA", rtol=rtol, atol=1e-2 * rtol * scale, t_eval=t)
    if sol.status != 0:
        raise RuntimeError(sol.message)
    return t, sol.y


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("what", choices=["response", "ride"])
    ap.add_argument(
        "--config", type=Path, default=Path(__file__).resolve().parents[1] / "examples" / "quarter_car.toml"
    )
    ap.add_argument("--amplitudes-mm", type=float, nargs="+", default=[0.3, 1.0])
    ap.add_argument("--frequencies", type=float, nargs="+", default=list(np.logspace(np.log10(0.5), np.log10(30), 13)))
    ap.add_argument("--seconds", type=float, default=15.0)
    ap.add_argument("--speed-kmh", type=float, default=80.0)
    ap.add_argument("--rtol", type=float, default=1e-8)
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    if args.what == "response":
        t0 = time.perf_counter()
        for r in response(cfg, [a * 1e-3 for a in args.amplitudes_mm], args.frequencies, rtol=args.rtol):
            print(" ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()), flush=True)
        print(f"# total {time.perf_counter() - t0:.1f} s")
    else:
        # an ISO 8608 class C road by the same random-phase synthesis (seed 1)
        v = args.speed_kmh / 3.6
        step = 0.05
        L = v * args.seconds
        N = int(round(L / step)) + 1
        dn = 1 / (N * step)
        n = np.arange(N // 2 + 1) * dn
        amp = np.where((n >= 0.01) & (n <= 10.0), np.sqrt(2 * 256e-6 * (np.maximum(n, 1e-9) / 0.1) ** -2 * dn), 0.0)
        ph = np.random.default_rng(1).uniform(0, 2 * np.pi, n.size)
        h = np.fft.irfft(N * amp * np.exp(1j * ph) / 2, n=N)
        x = np.arange(N) * step
        (t, acc, ft, z, *_), wall = ride(cfg, x / v, h, rtol=args.rtol)
        W = (cfg["M"] + cfg["m"]) * cfg["g"]
        print(
            f"ride {args.seconds} s at {args.speed_kmh} km/h: body accel rms {np.std(acc):.6g} m/s^2, "
            f"wheel load ratio rms {np.std(ft) / W:.6g}, stroke rms {np.std(z) * 1e3:.6g} mm; {wall:.2f} s"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
