"""Plain scipy peer of the full car with an LFD at every corner (the speed baseline of the full car).

What a chassis engineer would write by hand: a Python right-hand side, ``solve_ivp(method="LSODA")``,
Newton shooting (finite-difference monodromy matrix) for the periodic state under a harmonic road,
and a ride over a sampled one- or two-track road (cubic spline in distance). It does **not** import
``airspring``: the LFD files are read and levelled by ``baseline_vehicle.load_lfd`` (on
``baseline.py``'s TOML reader) and each strut's right-hand side is ``baseline_vehicle.make_strut``.

Coordinates (SI, from static equilibrium, up positive): body heave ``x``, pitch ``th`` (nose up),
roll ``ph`` (left side up); wheels ``x_c`` for the corners ``c = fl, fr, rl, rr``. Small angles:

    body corner    x_bc = x + l_c th + s_c ph,   l = +a front, -b rear;  s = +t/2 left, -t/2 right
    compression    z_c = x_c - x_bc,  zdot_c = v_c - v_bc
    strut force    F_c = F_LFD,c(z_c, zdot_c) + sign_c k_axle (z_left - z_right)   (sign +1 left, -1 right)
    tire force     F_t,c = max(0, P_c + k_t (u_c - x_c) + c_t (udot_c - v_c)),  P_c = W_c + m_w g
    body           M xdd = sum_c F_c - M g
                   I_pitch thdd = a (F_fl + F_fr) - b (F_rl + F_rr)
                   I_roll  phdd = (t_f / 2)(F_fl - F_fr) + (t_r / 2)(F_rl - F_rr)
    wheels         m_w,c xdd_c = F_t,c - F_c - m_w,c g

with the static body loads W_front = M g b / L / 2, W_rear = M g a / L / 2 (b = L - a) on which each
corner's LFD is levelled: p_0 = p_a + W / sum A_T,i, so that F_LFD(0, 0) = W. The rear wheels meet
the front wheels' track ``L / v`` later; before the road's first sample and after its last the
height is held (zero rate).

States: per corner (fl, fr, rl, rr) its chambers' ``m_i, U_i`` and its Maxwell branch forces, then
``x, v, th, om_th, ph, om_ph`` and ``x_c, v_c`` per corner.

Usage::

    python benchmarks/baseline_full_car.py response --config examples/full_car.toml -a 1 -f 1 5 --speed 60 \
        --tracks parallel opposite
    python benchmarks/baseline_full_car.py ride --config examples/full_car.toml --road road.csv --speed 60 --seconds 15
"""

from __future__ import annotations

import argparse
import bisect
import json
import math
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parent))
import baseline as _lfd  # noqa: E402  (the LFD peer: its chamber states and scales)
import baseline_vehicle as _qc  # noqa: E402  (the quarter-car peer: LFD reader and strut right-hand side)

__all__ = [
    "CORNERS",
    "load_config",
    "make_rhs",
    "rest_state",
    "harmonic_point",
    "response",
    "read_road",
    "ride",
    "ride_summary",
    "main",
]

_lfd._UNITS.update({"kg*m^2": (1.0, 0.0), "kg m^2": (1.0, 0.0), "m": (1.0, 0.0), "mm": (1e-3, 0.0), "cm": (1e-2, 0.0)})
_q = _qc._q
CORNERS = ("fl", "fr", "rl", "rr")
#: the mechanical states after the struts' states
MECH = ("x", "v", "th", "om_th", "ph", "om_ph")


def _positive(table: dict, key: str, where: str, default=None, strict: bool = True) -> float:
    """``table[key]`` in SI, > 0 (or >= 0 with ``strict=False``); a ValueError naming the key."""
    if key not in table:
        if default is None:
            raise ValueError(f"{where}.{key}: missing")
        return float(default)
    value = _q(table[key])
    if not (value > 0.0 if strict else value >= 0.0):
        raise ValueError(f"{where}.{key} = {table[key]!r}: expected {'>' if strict else '>='} 0")
    return value


def load_config(path) -> dict:
    """The full car of a TOML file with ``[vehicle] kind = "full"`` (SI; the LFD files levelled on their corners).

    Returns a dict with ``M, Ip, Ir, L, a, b, g`` and per axle (``front``, ``rear``) ``lfd`` (the
    baseline_vehicle LFD dict), ``m, kt, ct, t, k_arb, W, P`` (wheel mass, tire stiffness and
    damping, track, anti-roll stiffness, static body load and static wheel load of one corner).
    """
    path = Path(path)
    with open(path, "rb") as fh:
        raw = tomllib.load(fh)
    veh = raw.get("vehicle")
    if not isinstance(veh, dict) or veh.get("kind") != "full":
        raise ValueError(f'{path}: vehicle.kind: expected "full"')
    car = dict(
        M=_positive(veh, "body_mass", "vehicle"),
        Ip=_positive(veh, "pitch_inertia", "vehicle"),
        Ir=_positive(veh, "roll_inertia", "vehicle"),
        L=_positive(veh, "wheelbase", "vehicle"),
        a=_positive(veh, "cg_to_front_axle", "vehicle"),
        g=_positive(veh, "gravity", "vehicle", default=_qc.G_STANDARD),
    )
    if not car["a"] < car["L"]:
        raise ValueError(
            f"vehicle.cg_to_front_axle = {veh['cg_to_front_axle']!r}: expected inside the "
            f"wheelbase ({veh['wheelbase']})"
        )
    car["b"] = car["L"] - car["a"]
    for axle, arm in (("front", car["b"]), ("rear", car["a"])):
        where = f"vehicle.{axle}"
        t = veh.get(axle)
        if not isinstance(t, dict) or "lfd" not in t:
            raise ValueError(f"{where}.lfd: missing")
        lfd_path = path.parent / t["lfd"]
        try:
            with open(lfd_path, "rb") as fh:
                lraw = tomllib.load(fh)
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise ValueError(f"{where}.lfd = {t['lfd']!r}: {lfd_path} cannot be read ({exc})") from None
        W = car["M"] * car["g"] * arm / car["L"] / 2.0
        lfd = _qc.load_lfd(lraw, W)
        if not lfd["levelled"]:
            raise NotImplementedError(f"{where}.lfd: the peer runs levelled LFDs only (no pressure in [initial])")
        m = _positive(t, "wheel_mass", where)
        car[axle] = dict(
            lfd=lfd,
            m=m,
            kt=_positive(t, "tire_stiffness", where),
            ct=_positive(t, "tire_damping", where, default=0.0, strict=False),
            t=_positive(t, "track", where),
            k_arb=_positive(t, "anti_roll_stiffness", where, default=0.0, strict=False),
            W=W,
            P=W + m * car["g"],
        )
    return car


def _layout(car: dict) -> dict:
    """State offsets: per corner the chamber block ``ig`` (2n states) and the Maxwell block ``iq``; ``im`` mechanics."""
    ig, iq, o = [], [], 0
    for c in CORNERS:
        lfd = car["front" if c[0] == "f" else "rear"]["lfd"]
        ig.append(o)
        iq.append(o + 2 * len(lfd["V0"]))
        o += 2 * len(lfd["V0"]) + len(lfd["maxwell_c"])
    return dict(ig=ig, iq=iq, im=o, iw=[o + 6 + 2 * k for k in range(4)], size=o + 14)


def make_rhs(car: dict, road):
    """``rhs(t, y)`` and ``outputs(t, Y)``; ``road(t) -> (u, udot)``, two 4-lists (fl, fr, rl, rr) [m, m/s]."""
    lay = _layout(car)
    im, iw = lay["im"], lay["iw"]
    M, Ip, Ir, g, a, b = car["M"], car["Ip"], car["Ir"], car["g"], car["a"], car["b"]
    ax = [car["front"], car["front"], car["rear"], car["rear"]]
    lever = [a, a, -b, -b]
    side = [ax[k]["t"] / 2.0 * (1.0 if k % 2 == 0 else -1.0) for k in range(4)]
    struts = [_qc.make_strut(ax[k]["lfd"], lay["ig"][k], lay["iq"][k]) for k in range(4)]
    kf, kr = car["front"]["k_arb"], car["rear"]["k_arb"]
    hf, hr = car["front"]["t"] / 2.0, car["rear"]["t"] / 2.0
    P = [c["P"] for c in ax]
    kt = [c["kt"] for c in ax]
    ct = [c["ct"] for c in ax]
    mw = [c["m"] for c in ax]

    def corners(t, y):
        """Strut forces (with the bars), compressions, rates, pressures and tire forces."""
        x, v, th, om, ph, oph = y[im : im + 6]
        u, ud = road(t)
        F, z, zd, p, ft = [0.0] * 4, [0.0] * 4, [0.0] * 4, [None] * 4, [0.0] * 4
        for k in range(4):
            xw, vw = y[iw[k]], y[iw[k] + 1]
            z[k] = xw - (x + lever[k] * th + side[k] * ph)
            zd[k] = vw - (v + lever[k] * om + side[k] * oph)
            F[k], p[k] = struts[k][0](y, z[k], zd[k])
            f = P[k] + kt[k] * (u[k] - xw) + ct[k] * (ud[k] - vw)
            ft[k] = f if f > 0.0 else 0.0
        bf, br = kf * (z[0] - z[1]), kr * (z[2] - z[3])
        F[0] += bf
        F[1] -= bf
        F[2] += br
        F[3] -= br
        return F, z, zd, p, ft

    def body_accel(F):
        return (
            sum(F) / M - g,
            (a * (F[0] + F[1]) - b * (F[2] + F[3])) / Ip,
            (hf * (F[0] - F[1]) + hr * (F[2] - F[3])) / Ir,
        )

    def rhs(t, y):
        F, z, zd, p, ft = corners(t, y)
        out = [0.0] * lay["size"]
        for k in range(4):
            dgas, dq = struts[k][1](y, z[k], zd[k], p[k])
            ig, iq = lay["ig"][k], lay["iq"][k]
            out[ig : ig + len(dgas)] = dgas
            out[iq : iq + len(dq)] = dq
            out[iw[k]] = y[iw[k] + 1]
            out[iw[k] + 1] = (ft[k] - F[k]) / mw[k] - g
        acc = body_accel(F)
        out[im : im + 6] = [y[im + 1], acc[0], y[im + 3], acc[1], y[im + 5], acc[2]]
        return out

    def outputs(t, Y) -> dict:
        """At the times ``t``: body accelerations [m/s^2, rad/s^2], positions [m, rad], per corner
        tire force [N], stroke [m], wheel [m], road [m] (arrays; the per-corner ones shaped (4, N))."""
        t = np.atleast_1d(t)
        rows = []
        for k, tk in enumerate(t):
            F, z, _, _, ft = corners(tk, Y[:, k])
            rows.append((*body_accel(F), *ft, *z))
        R = np.array(rows).T
        return dict(
            heave_accel=R[0],
            pitch_accel=R[1],
            roll_accel=R[2],
            tire_force=R[3:7],
            stroke=R[7:11],
            heave=Y[im],
            pitch=Y[im + 2],
            roll=Y[im + 4],
            wheel=Y[iw],
            road=np.array([road(tk)[0] for tk in t]).T,
        )

    return rhs, outputs


def rest_state(car: dict) -> tuple[np.ndarray, np.ndarray]:
    """Static equilibrium (every LFD levelled: z = 0, its chambers at p_0, T_0) and the state scales."""
    ys, ss = [], []
    for c in CORNERS:
        lfd = car["front" if c[0] == "f" else "rear"]["lfd"]
        y_gas, s_gas = _lfd._state_scales(lfd)
        nq = len(lfd["maxwell_c"])
        ys += [y_gas, np.zeros(nq)]
        ss += [s_gas, np.full(nq, 10.0)]
    ys.append(np.zeros(14))
    ss.append(np.array([1e-3, 1e-2] * 7))
    return np.concatenate(ys), np.concatenate(ss)


def harmonic_road(car: dict, amplitude: float, frequency: float, speed: float, tracks: str):
    """``road(t)`` of u_L = A sin(w t) and u_R = +-u_L at the front, the rear ``L / speed`` later."""
    if tracks not in ("parallel", "opposite"):
        raise ValueError(f"--tracks {tracks!r}: expected parallel or opposite")
    sgn = 1.0 if tracks == "parallel" else -1.0
    w = 2.0 * math.pi * frequency
    delay = car["L"] / speed

    def road(t):
        sf, cf = math.sin(w * t), math.cos(w * t)
        sr, cr = math.sin(w * (t - delay)), math.cos(w * (t - delay))
        u = [amplitude * sf, sgn * amplitude * sf, amplitude * sr, sgn * amplitude * sr]
        ud = [amplitude * w * cf, sgn * amplitude * w * cf, amplitude * w * cr, sgn * amplitude * w * cr]
        return u, ud

    return road


def _shoot(car, rhs, T, rtol, tol, warmup, max_newton):
    """Newton shooting for y(T) = y(0) (baseline_vehicle's, one mass constraint per strut).

    Returns the state, its residual (relative to the scales), the iterations and the atol used.
    """
    y, scale = rest_state(car)
    lay = _layout(car)
    atol = 1e-2 * rtol * scale
    mass_rows = [(lay["ig"][c], len(car["front" if c < 2 else "rear"]["lfd"]["V0"])) for c in range(4)]

    def period(y0):
        sol = solve_ivp(rhs, (0.0, T), y0, method="LSODA", rtol=rtol, atol=atol)
        if sol.status != 0:
            raise RuntimeError(sol.message)
        return sol.y[:, -1]

    y, res, it = _qc.newton_shooting(period, y, scale, mass_rows, rtol, tol, warmup, max_newton)
    return y, res, it, atol


def harmonic_point(
    car, amplitude, frequency, speed, tracks="parallel", rtol=1e-8, tol=None, warmup=5, max_newton=15, samples=256
) -> dict:
    """Periodic state under the harmonic road of ``harmonic_road``: first-harmonic amplitudes (dict).

    ``amplitude`` [m], ``frequency`` [Hz], ``speed`` [m/s]; ``tol`` the shooting tolerance on the
    one-period residual relative to the state scales, default ``10 * rtol``. Gains are first-harmonic
    amplitudes over the road amplitude; ``wheel_load_ratio_c`` the tire force's over ``P_c``.
    """
    t0 = time.perf_counter()
    tol = 10 * rtol if tol is None else tol
    T = 1.0 / frequency
    rhs, outputs = make_rhs(car, harmonic_road(car, amplitude, frequency, speed, tracks))
    y, res, it, atol = _shoot(car, rhs, T, rtol, tol, warmup, max_newton)
    sol = solve_ivp(rhs, (0.0, T), y, method="LSODA", rtol=rtol, atol=atol, dense_output=True)
    t = np.arange(samples) * T / samples
    o = outputs(t, sol.sol(t))
    e = 2.0 / samples * np.exp(-2j * math.pi * frequency * t)
    amp = lambda s: float(abs(np.sum(s * e)))  # noqa: E731
    P = [car["front"]["P"]] * 2 + [car["rear"]["P"]] * 2
    row = dict(
        road_amplitude_mm=amplitude * 1e3,
        frequency_hz=frequency,
        tracks=tracks,
        body_heave_gain=amp(o["heave"]) / amplitude,
        body_pitch_gain_rad_per_m=amp(o["pitch"]) / amplitude,
        body_roll_gain_rad_per_m=amp(o["roll"]) / amplitude,
        body_accel_m_s2=amp(o["heave_accel"]),
    )
    for k, c in enumerate(CORNERS):
        row[f"wheel_load_ratio_{c}"] = amp(o["tire_force"][k]) / P[k]
    for k, c in enumerate(CORNERS):
        row[f"stroke_gain_{c}"] = amp(o["stroke"][k]) / amplitude
    row.update(converged=res <= tol, residual=res, newton=it, seconds=time.perf_counter() - t0)
    return row


def response(car, amplitudes, frequencies, speed, tracks=("parallel",), **kw) -> list[dict]:
    """``harmonic_point`` for every track pattern x amplitude x frequency; a point that fails is ``converged=False``."""
    rows = []
    for tr in tracks:
        for a in amplitudes:
            for f in frequencies:
                try:
                    rows.append(harmonic_point(car, a, f, speed, tr, **kw))
                except (RuntimeError, np.linalg.LinAlgError) as exc:
                    rows.append(
                        dict(road_amplitude_mm=a * 1e3, frequency_hz=f, tracks=tr, converged=False, error=str(exc))
                    )
    return rows


def read_road(path) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """A road CSV (``#`` comments): ``distance_m, height_mm`` (one track) or ``distance_m, left_mm, right_mm``.

    Returns distance [m] (shifted to start at 0), left and right heights [m], and whether it has two tracks.
    """
    path = Path(path)
    lines = [ln for ln in path.read_text(encoding="utf-8").splitlines() if ln.strip() and not ln.startswith("#")]
    if not lines:
        raise ValueError(f"{path}: no header line (expected distance_m, height_mm or distance_m, left_mm, right_mm)")
    names = [s.strip() for s in lines[0].split(",")]
    try:
        data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]]).reshape(len(lines) - 1, len(names))
    except ValueError as exc:
        raise ValueError(f"{path}: expected {len(names)} numbers per row ({exc})") from None
    col = {n: data[:, k] for k, n in enumerate(names)}
    if "distance_m" not in col or not ("height_mm" in col or {"left_mm", "right_mm"} <= col.keys()):
        raise ValueError(
            f"{path}: expected the columns distance_m, height_mm or distance_m, left_mm, right_mm; "
            f"found {', '.join(names)}"
        )
    x = col["distance_m"]
    if x.size < 4 or np.any(np.diff(x) <= 0):
        raise ValueError(f"{path}: distance_m must increase strictly over at least 4 rows")
    two = "left_mm" in col
    left = col["left_mm" if two else "height_mm"] * 1e-3
    right = col["right_mm"] * 1e-3 if two else left
    return x - x[0], left, right, two


def _track(x, h):
    """``f(s) -> (h, dh/ds)`` of the cubic spline through (x, h), held outside [x_0, x_-1] (zero slope)."""
    from scipy.interpolate import CubicSpline

    sp = CubicSpline(x, h)
    knots = list(sp.x)
    c = [list(col) for col in sp.c.T]  # per interval: c3, c2, c1, c0 in (s - x_i)
    lo, hi = knots[0], knots[-1]

    def f(s):
        if s <= lo:
            return float(h[0]), 0.0
        if s >= hi:
            return float(h[-1]), 0.0
        i = min(bisect.bisect_right(knots, s) - 1, len(c) - 1)
        d = s - knots[i]
        c3, c2, c1, c0 = c[i]
        return ((c3 * d + c2) * d + c1) * d + c0, (3.0 * c3 * d + 2.0 * c2) * d + c1

    return f


def ride(car, distance, left, right, speed, seconds=None, rtol=1e-8, fs=500.0):
    """Ride from static equilibrium at ``speed`` [m/s] over the two tracks (distance [m], heights [m]).

    The front wheels are at ``speed * t``, the rear ones ``L`` behind. Lasts ``seconds`` or until
    the front wheels reach the road's end. Returns ``(t, outputs)`` sampled at ``fs`` [Hz] (the
    ``outputs`` dict of :func:`make_rhs`) and the wall time [s].
    """
    t0 = time.perf_counter()
    fl = _track(distance, left)
    fr = fl if right is left else _track(distance, right)
    L = car["L"]

    def road(t):
        s = speed * t
        (a, da), (b, db), (c, dc), (d, dd) = fl(s), fr(s), fl(s - L), fr(s - L)
        return [a, b, c, d], [speed * da, speed * db, speed * dc, speed * dd]

    t_end = float(distance[-1]) / speed if seconds is None else min(seconds, float(distance[-1]) / speed)
    rhs, outputs = make_rhs(car, road)
    t, Y = _qc.integrate_ride(rhs, *rest_state(car), t_end, rtol, fs)
    return (t, outputs(t, Y)), time.perf_counter() - t0


def ride_summary(car, out: dict) -> dict:
    """rms of the body accelerations (standard deviations), wheel-load ratio rms (std of F_t / P),
    stroke rms (std) and lift-off fraction per corner."""
    P = [car["front"]["P"]] * 2 + [car["rear"]["P"]] * 2
    s = dict(
        heave_accel_rms_m_s2=float(np.std(out["heave_accel"])),
        pitch_accel_rms_rad_s2=float(np.std(out["pitch_accel"])),
        roll_accel_rms_rad_s2=float(np.std(out["roll_accel"])),
    )
    for k, c in enumerate(CORNERS):
        s[f"wheel_load_ratio_rms_{c}"] = float(np.std(out["tire_force"][k]) / P[k])
    for k, c in enumerate(CORNERS):
        s[f"stroke_rms_mm_{c}"] = float(np.std(out["stroke"][k]) * 1e3)
    for k, c in enumerate(CORNERS):
        s[f"lift_off_fraction_{c}"] = float(np.mean(out["tire_force"][k] <= 0.0))
    return s


def _fmt(row: dict) -> str:
    return " ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("what", choices=["response", "ride"])
    ap.add_argument("--config", type=Path, default=Path(__file__).resolve().parents[1] / "examples" / "full_car.toml")
    ap.add_argument("--speed", type=float, default=60.0, help="[km/h]")
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--json", type=Path, default=None, help="also write the results to this JSON file")
    ap.add_argument("-a", "--amplitudes-mm", type=float, nargs="+", default=[1.0])
    ap.add_argument(
        "-f",
        "--frequencies",
        type=float,
        nargs="+",
        default=list(np.logspace(np.log10(0.5), np.log10(30.0), 12)),
        help="[Hz]",
    )
    ap.add_argument("--tracks", nargs="+", choices=["parallel", "opposite"], default=["parallel"])
    ap.add_argument("--road", type=Path, help="road CSV (ride): distance_m, height_mm or distance_m, left_mm, right_mm")
    ap.add_argument("--seconds", type=float, default=None, help="ride duration [s] (default: the whole road)")
    args = ap.parse_args(argv)
    if args.speed <= 0:
        ap.error(f"--speed {args.speed}: expected > 0 km/h")
    if min(args.amplitudes_mm) <= 0 or min(args.frequencies) <= 0:
        ap.error("-a/--amplitudes-mm and -f/--frequencies: expected values > 0")
    try:
        car = load_config(args.config)
        if args.what == "ride":
            if args.road is None:
                ap.error("ride needs --road FILE")
            x, left, right, _ = read_road(args.road)
    except (ValueError, KeyError, OSError, NotImplementedError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    v = args.speed / 3.6
    t0, c0 = time.perf_counter(), time.process_time()
    if args.what == "response":
        rows = []
        for r in response(
            car, [a * 1e-3 for a in args.amplitudes_mm], args.frequencies, v, args.tracks, rtol=args.rtol
        ):
            print(_fmt(r), flush=True)
            rows.append(r)
        result = dict(rows=rows)
        ok = all(r["converged"] for r in rows)
    else:
        (t, out), wall = ride(car, x, left, right, v, args.seconds, rtol=args.rtol)
        result = dict(seconds_ridden=float(t[-1]), **ride_summary(car, out))
        print(_fmt(result))
        ok = True
    total, cpu = time.perf_counter() - t0, time.process_time() - c0
    per = f" ({total / len(result['rows']):.2f} s per point)" if "rows" in result else ""
    print(f"# total {total:.2f} s wall{per}, {cpu:.2f} s CPU (one core)")
    if args.json is not None:
        args.json.write_text(json.dumps(dict(result, seconds=total, cpu_seconds=cpu, rtol=args.rtol), indent=1))
    if not ok:
        print("warning: some points did not converge (converged=False)", file=sys.stderr)
    return 0 if ok else 3


if __name__ == "__main__":
    sys.exit(main())
