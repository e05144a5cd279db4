"""The LFD as a force element (ForceElement) and as an FMI 2.0 co-simulation FMU, validated with FMPy.

References are independent integrations of the same model on the same input: the library's
:func:`airspring.simulate` (one integration over the whole history, the exact harmonic or the
cubic spline of a sampled record) and the ``airspring simulate`` command on a CSV record.
"""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from airspring import Harmonic, load_config, simulate
from airspring.analysis.force_element import ForceElement, extrapolate

CONFIG = """
name = "two-chamber LFD with bellows"
[ambient]
pressure = "1 bar"
temperature = "20 degC"
[initial]
pressure = "9 bar"
temperature = "20 degC"
[heat_transfer]
coefficient = "20 W/(m^2*K)"
[[chamber]]
name = "upper"
volume = "1.5 L"
displacement_area = "200 cm^2"
wall_area = "800 cm^2"
[[chamber]]
name = "lower"
volume = "1.5 L"
displacement_area = "-120 cm^2"
wall_area = "800 cm^2"
[[valve]]
between = ["upper", "lower"]
kind = "orifice"
area = "4 mm^2"
[[element]]
kind = "coulomb"
slip_force = "40 N"
stiffness = "200 N/mm"
[[element]]
kind = "maxwell"
stiffness = ["20 N/mm", "10 N/mm"]
relaxation_time = ["10 ms", "100 ms"]
elastic_stiffness = "5 N/mm"
"""
A, F_HZ = 3e-3, 5.0  # harmonic input: 3 mm at 5 Hz
W = 2 * np.pi * F_HZ


@pytest.fixture(scope="module")
def config_path(tmp_path_factory):
    p = tmp_path_factory.mktemp("fmu_cfg") / "lfd_bellows.toml"
    p.write_text(CONFIG, encoding="utf-8")
    return p


@pytest.fixture(scope="module")
def model(config_path):
    return load_config(config_path)


@pytest.fixture(scope="module")
def fmu_path(model, tmp_path_factory):
    """The FMU of the model, built once for this module."""
    from airspring.fmu import build_fmu

    return build_fmu(model, tmp_path_factory.mktemp("fmu") / "lfd.fmu")


def _harmonic_input(t):
    return A * np.sin(W * t), A * W * np.cos(W * t)


def _run_fmu(fmu_path, t, z, zdot, dt, start_values=None, output=("F",)):
    from fmpy import simulate_fmu

    sig = np.array(list(zip(t, z, zdot)), dtype=[("time", float), ("z", float), ("zdot", float)])
    return simulate_fmu(
        str(fmu_path),
        stop_time=float(t[-1]),
        step_size=dt,
        output_interval=dt,
        input=sig,
        start_values=start_values or {},
        output=list(output),
    )


# -- the library stepper ------------------------------------------------------------------------


def test_extrapolate_is_exact_for_a_cubic():
    # the Hermite cubic through two samples of a cubic is that cubic
    z = lambda t: 1 - 2 * t + 0.5 * t**2 + 0.25 * t**3  # noqa: E731
    v = lambda t: -2 + t + 0.75 * t**2  # noqa: E731
    zz, vv = extrapolate((0.2, z(0.2), v(0.2)), (0.5, z(0.5), v(0.5)), 0.9)
    assert zz == pytest.approx(z(0.9), rel=1e-12) and vv == pytest.approx(v(0.9), rel=1e-12)


def test_force_element_matches_simulate(model):
    """Stepped at 1 ms with the exact input at both ends of each step, against one integration.

    Both integrate with rtol = 1e-8; the Hermite segment differs from the sine by at most
    (w h)^4 / 384 ~ 2.5e-9 of the amplitude at 1 ms: 1e-5 of the force range is a loose bound
    (measured 1.6e-7)."""
    dt, T = 1e-3, 0.4
    tk = np.arange(0, T + dt / 2, dt)
    ref = simulate(model, Harmonic(A, F_HZ), t_out=tk)
    fe = ForceElement(model, z0=0.0, zdot0=A * W, length_scale=2 * A)
    outs = [fe.output] + [fe.step(t, *_harmonic_input(t)) for t in tk[1:]]
    span = np.ptp(ref.force)
    for name in ("force", "force_gas", "force_elements"):
        got = np.array([getattr(o, name) for o in outs])
        assert np.abs(got - getattr(ref, name)).max() < 1e-5 * span, name
    p = np.array([o.pressure for o in outs])
    assert np.abs(p - ref.pressure).max() < 1e-6 * ref.pressure.max()


def test_force_element_mass_flow_is_the_valve_law(model):
    """The valve flow observable: positive from upper to lower when the upper chamber is compressed,
    and the upper chamber's mass balance dm/dt = -mdot (the only valve), by central differences of
    the mass m = p V / (R T) over 2 x 0.1 ms (second order: 1e-4 relative)."""
    dt = 1e-4
    fe = ForceElement(model, zdot0=A * W, length_scale=2 * A)
    outs = [fe.output] + [fe.step(t, *_harmonic_input(t)) for t in np.arange(1, 201) * dt]
    ch = model.chambers[0]

    def mass(o):
        return o.pressure[0] * ch.volume_at(o.z) / (model.gas.gas_constant * o.temperature[0])

    k = 100
    dmdt = (mass(outs[k + 1]) - mass(outs[k - 1])) / (2 * dt)
    assert outs[k].mass_flow[0] > 0
    assert -dmdt == pytest.approx(outs[k].mass_flow[0], rel=1e-4)


def test_force_element_rollback_and_bytes(model):
    fe = ForceElement(model, zdot0=A * W)
    for t in np.arange(1, 40) * 1e-3:
        fe.step_extrapolated(t + 1e-3, *_harmonic_input(t))
    saved, data = fe.state(), fe.to_bytes()
    t = fe.time
    first = fe.step_extrapolated(t + 1e-3, *_harmonic_input(t))
    fe.restore(saved)
    again = fe.step_extrapolated(t + 1e-3, *_harmonic_input(t))
    fe.restore(fe.from_bytes(data))
    third = fe.step_extrapolated(t + 1e-3, *_harmonic_input(t))
    assert first.force == again.force == third.force  # bit for bit
    assert np.array_equal(first.pressure, third.pressure)
    with pytest.raises(ValueError, match="not a serialized state"):
        fe.from_bytes(data[:-8])


def test_force_element_redoes_a_missed_step(model):
    """The first extrapolated step holds the rate; when the next input shows the miss, that step is
    redone onto the true input: the state at t1 is then exactly that of stepping with both ends known."""
    z = lambda t: 0.5 * 40.0 * t**2  # noqa: E731 -- accelerating from rest: 40 m/s^2
    v = lambda t: 40.0 * t  # noqa: E731
    dt = 2e-3
    a = ForceElement(model)
    a.step_extrapolated(dt, z(0.0), v(0.0))  # predicts z(dt) = 0 (rate 0 held)
    assert a.output.z == 0.0
    a.step_extrapolated(2 * dt, z(dt), v(dt))  # misses by 80 um: the first step is redone
    b = ForceElement(model)
    b.step(dt, z(dt), v(dt))
    redone = a.state().before
    assert redone.time == dt and np.array_equal(redone.y, b.state().y) and np.array_equal(redone.hist, b.state().hist)


def test_force_element_failed_step_leaves_the_state(model):
    """An input that squeezes the upper chamber to nothing (1.5 L over 200 cm^2: 75 mm) is refused
    with the chamber named, and the element is as it was: the next good step gives what it would have."""
    fe = ForceElement(model, zdot0=A * W)
    for t in np.arange(0, 20) * 1e-3:
        fe.step_extrapolated(t + 1e-3, *_harmonic_input(t))
    before, t = fe.state(), fe.time
    with pytest.raises(ValueError, match="chamber 'upper'"):
        fe.step_extrapolated(t + 1e-3, 0.2, 0.0)
    after = fe.state()
    assert after.time == before.time and np.array_equal(after.y, before.y) and after.previous == before.previous
    good = fe.step_extrapolated(t + 1e-3, *_harmonic_input(t)).force
    fe.restore(before)
    assert fe.step_extrapolated(t + 1e-3, *_harmonic_input(t)).force == good


def test_force_element_set_model_keeps_the_state(model):
    """A closed valve after 0.1 s: the state carries on (same force at the switch) and the
    spring then stiffens towards c_inf (the force swing grows)."""
    fe = ForceElement(model, zdot0=A * W)
    for t in np.arange(1, 101) * 1e-3:
        fe.step(t, *_harmonic_input(t))
    before = fe.output.force
    closed = model.replace(valves=[model.valves[0].__class__(between=(0, 1), area=0.0)])
    fe.set_model(closed)
    assert fe.output.force == pytest.approx(before, rel=1e-12)
    assert fe.output.mass_flow[0] == 0.0
    with pytest.raises(ValueError, match="state layout"):
        fe.set_model(model.replace(elements=()))


# -- the FMU ------------------------------------------------------------------------------------


def test_validate_fmu_and_model_description(fmu_path):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu_path)) == []
    md = read_model_description(str(fmu_path))
    v = {x.name: x for x in md.modelVariables}
    assert (v["z"].causality, v["z"].unit) == ("input", "m")
    assert (v["zdot"].causality, v["zdot"].unit) == ("input", "m/s")
    assert (v["F"].causality, v["F"].unit) == ("output", "N")
    for name, unit in (("p_upper", "Pa"), ("T_lower", "K"), ("mdot_0", "kg/s"), ("F_gas", "N"), ("F_bellows", "N")):
        assert (v[name].causality, v[name].unit) == ("output", unit)
    assert (v["valve_0_area"].variability, v["valve_0_area"].unit, float(v["valve_0_area"].start)) == (
        "tunable",
        "m2",
        4e-6,
    )
    assert v["heat_transfer_coefficient"].unit == "W/(m2.K)" and v["initial_pressure"].variability == "fixed"
    assert all(x.description for x in md.modelVariables)
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate


@pytest.mark.parametrize("dt", [1e-4, 1e-3, 5e-3])
def test_fmu_harmonic_matches_simulate(fmu_path, model, dt):
    """FMPy's master at communication step dt against one integration of the exact harmonic.

    The FMU gets z, zdot at the start of each step and predicts the end (cubic through the last
    two inputs; the rate held on the first step): measured errors 2e-7 (0.1 ms), 4e-6 (1 ms),
    3e-4 (5 ms) of the force range, growing as h^3 (docs/fmu.md). The required bound: 0.1 %."""
    T = 0.4
    t = np.arange(0, T + dt / 2, dt)
    ref = simulate(model, Harmonic(A, F_HZ), t_out=t)
    r = _run_fmu(fmu_path, t, *_harmonic_input(t), dt)
    assert np.allclose(r["time"], t, atol=1e-12)
    assert np.abs(r["F"] - ref.force).max() < 1e-3 * np.ptp(ref.force)


@pytest.fixture(scope="module")
def record(tmp_path_factory):
    """A synthetic smooth displacement record (three sines 1-6 Hz with seeded phases, rising from rest), 1 kHz."""
    rng = np.random.default_rng(11)
    t = np.arange(0, 0.4 + 5e-4, 1e-3)
    ramp = 1 - np.exp(-((t / 0.05) ** 2))
    z = ramp * sum(
        a * np.sin(2 * np.pi * f * t + p)
        for a, f, p in zip((2e-3, 1e-3, 0.5e-3), (1.3, 3.1, 6.0), rng.uniform(0, 2 * np.pi, 3))
    )
    p = tmp_path_factory.mktemp("rec") / "stroke.csv"
    p.write_text(
        "# synthetic displacement record\ntime_s,displacement_mm\n"
        + "".join(f"{a:.6f},{b * 1e3:.9f}\n" for a, b in zip(t, z)),
        encoding="utf-8",
    )
    return p


@pytest.mark.parametrize("dt", [1e-4, 1e-3, 5e-3])
def test_fmu_csv_matches_cli_simulate(fmu_path, config_path, model, record, cli, tmp_path, dt):
    """The FMU fed from the same record (its cubic spline and its derivative at the communication
    points) against ``airspring simulate`` on the CSV, compared at the record's samples.

    The first step starts from rest but the record accelerates at once; with one input sample
    the FMU holds the rate, so its first output is off by the stiffness times the prediction
    error ``z(h) - z(0) - zdot(0) h`` (bounded here by the closed-valve gas stiffness c_inf plus
    every bellows stiffness, 5 % for the nonlinearity), and the step is redone once the next
    input arrives (ForceElement.step_extrapolated). After it: within 0.1 % of the force range."""
    import pandas as pd

    res = cli("simulate", config_path, "--displacement", record, "--out", tmp_path / "sim")
    assert res.exit_code == 0, res.stderr
    hist = pd.read_csv(tmp_path / "sim" / "history.csv")
    rec = pd.read_csv(record, comment="#")
    spline = CubicSpline(rec["time_s"].to_numpy(), rec["displacement_mm"].to_numpy() * 1e-3)
    t = np.arange(0, 0.4 + dt / 2, dt)
    r = _run_fmu(fmu_path, t, spline(t), spline(t, 1), dt)
    ts, want = hist["time_s"].to_numpy(), hist["force_n"].to_numpy()
    common = np.abs(ts / dt - np.round(ts / dt)) < 1e-6  # record samples that are communication points
    got = np.interp(ts[common], r["time"], r["F"])  # taken at communication points: no interpolation
    err = np.abs(got - want[common])
    assert common.sum() >= 80
    later = ts[common] > 1.5 * dt
    assert err[later].max() < 1e-3 * np.ptp(want)
    from airspring.analysis.linear import linear_summary

    k_max = linear_summary(model, [1e-3])["c_inf"] + 200e3 + 30e3 + 5e3  # gas (closed valve) + bellows [N/m]
    miss = abs(spline(dt) - spline(0.0) - spline(0.0, 1) * dt)
    assert err[~later].max() <= 1.05 * k_max * miss + 1e-6 * np.ptp(want)  # t = 0 (and t = dt if a sample)


def _slave(fmu_path, name="lfd"):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    d = extract(str(fmu_path))
    md = read_model_description(d)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    return fmu, {v.name: v.valueReference for v in md.modelVariables}


def test_fmu_rollback_reproduces_a_step(fmu_path):
    fmu, vr = _slave(fmu_path, "rollback")
    dt = 1e-3
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["z"], vr["zdot"]], list(_harmonic_input(0.0)))
    fmu.exitInitializationMode()
    t = 0.0
    for _ in range(30):
        fmu.setReal([vr["z"], vr["zdot"]], list(_harmonic_input(t)))
        fmu.doStep(t, dt)
        t += dt
    state = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(state)
    fmu.setReal([vr["z"], vr["zdot"]], list(_harmonic_input(t)))
    fmu.doStep(t, dt)
    first = fmu.getReal([vr["F"], vr["p_upper"], vr["mdot_0"]])
    fmu.setFMUstate(state)
    fmu.setReal([vr["z"], vr["zdot"]], list(_harmonic_input(t)))
    fmu.doStep(t, dt)
    again = fmu.getReal([vr["F"], vr["p_upper"], vr["mdot_0"]])
    fmu.setFMUstate(fmu.deSerializeFMUstate(blob))
    fmu.setReal([vr["z"], vr["zdot"]], list(_harmonic_input(t)))
    fmu.doStep(t, dt)
    third = fmu.getReal([vr["F"], vr["p_upper"], vr["mdot_0"]])
    fmu.freeFMUstate(state)
    fmu.terminate()
    fmu.freeInstance()
    assert first == again == third  # bit for bit


def test_fmu_failed_step_is_discarded(fmu_path):
    """A compression beyond the stroke: doStep returns fmi2Discard (FMPy raises) with the reason
    logged, and the FMU carries on from where it was when the master retries with a good input."""
    from fmpy.fmi1 import FMICallException

    fmu, vr = _slave(fmu_path, "discard")
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["z"], vr["zdot"]], [0.2, 0.0])
    with pytest.raises(FMICallException, match="discard"):
        fmu.doStep(0.0, 1e-3)
    fmu.setReal([vr["z"], vr["zdot"]], [0.0, 0.0])
    fmu.doStep(0.0, 1e-3)
    assert fmu.getReal([vr["F"]])[0] == pytest.approx(6400.0, rel=1e-9)
    fmu.terminate()
    fmu.freeInstance()


def test_fmu_parameter_changed_between_steps(fmu_path, model):
    """A tunable parameter set in step mode (the valve closed after 50 ms) acts from the next step:
    the FMU follows a ForceElement whose model is changed at the same instant."""
    fmu, vr = _slave(fmu_path, "tune")
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["z"], vr["zdot"]], list(_harmonic_input(0.0)))
    fmu.exitInitializationMode()
    fe = ForceElement(model, zdot0=A * W)
    closed = model.replace(valves=[model.valves[0].__class__(between=(0, 1), area=0.0)])
    dt, got, want = 1e-3, [], []
    for k in range(100):
        t = k * dt
        if k == 50:
            fmu.setReal([vr["valve_0_area"]], [0.0])
            fe.set_model(closed)
        fmu.setReal([vr["z"], vr["zdot"]], list(_harmonic_input(t)))
        fmu.doStep(t, dt)
        got.append(fmu.getReal([vr["F"], vr["mdot_0"]]))
        out = fe.step_extrapolated(t + dt, *_harmonic_input(t))
        want.append((out.force, out.mass_flow[0]))
    fmu.terminate()
    fmu.freeInstance()
    got, want = np.array(got), np.array(want)
    # round-off apart (the FMU's model is read back from its TOML resource): 1e-9 of the force
    assert np.abs(got[:, 0] - want[:, 0]).max() < 1e-9 * np.ptp(want[:, 0])
    assert np.all(got[50:, 1] == 0.0) and np.all(np.abs(np.array(got)[1:50, 1]) > 0)


def test_fmu_tunable_parameters_are_applied(fmu_path, model):
    """Valve area, heat transfer and the levelled load set in the host give the library's result
    for the model with those values (same tolerance as the harmonic test)."""
    dt, T = 1e-3, 0.2
    t = np.arange(0, T + dt / 2, dt)
    changed = model.replace(
        valves=[model.valves[0].__class__(between=(0, 1), area=1e-6, discharge_coefficient=0.8)],
        heat_transfer_coefficient=0.0,
        initial_pressure=model.pressure_for_load(5000.0, model.bearing_area(0.0), 1e5),
    )
    ref = simulate(changed, Harmonic(A, F_HZ), t_out=t)
    r = _run_fmu(
        fmu_path,
        t,
        *_harmonic_input(t),
        dt,
        start_values={
            "valve_0_area": 1e-6,
            "valve_0_discharge_coefficient": 0.8,
            "heat_transfer_coefficient": 0.0,
            "load": 5000.0,
            "level_to_load": True,
        },
    )
    assert r["F"][0] == pytest.approx(5000.0, rel=1e-9)  # levelled: the load at rest
    assert np.abs(r["F"] - ref.force).max() < 1e-3 * np.ptp(ref.force)


@pytest.mark.parametrize(
    "name, value", [("valve_0_area", -1e-6), ("initial_pressure", 0.0), ("valve_0_discharge_coefficient", float("nan"))]
)
def test_fmu_bad_parameter_is_an_error_not_a_crash(fmu_path, name, value):
    """The host gets an error status (FMPy raises) and a logged message naming the parameter;
    the process carries on and can run the FMU again."""
    from fmpy import simulate_fmu
    from fmpy.fmi1 import FMICallException

    messages = []
    with pytest.raises(FMICallException, match="fmi2SetReal failed"):
        simulate_fmu(
            str(fmu_path),
            stop_time=0.01,
            step_size=1e-3,
            start_values={name: value},
            logger=lambda *a: messages.append(a[-1].decode()),
            debug_logging=True,
        )
    assert any(f"parameter {name} = " in m for m in messages), messages
    r = simulate_fmu(str(fmu_path), stop_time=0.01, step_size=1e-3, output=["F"])
    assert r["F"][-1] == pytest.approx(6400.0, rel=1e-9)  # 8 bar over 80 cm^2 net bearing area at rest


def test_cli_fmu_writes_a_valid_fmu(cli, config_path, tmp_path):
    from fmpy.validation import validate_fmu

    out = tmp_path / "sub" / "lfd.fmu"
    res = cli("fmu", config_path, "--out", out)
    assert res.exit_code == 0, res.stderr
    assert validate_fmu(str(out)) == []
    assert [p.name for p in out.parent.iterdir()] == ["lfd.fmu"]


def test_cli_fmu_bad_config_same_error_as_check(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[chamber]]\nname = "a"\nvolume = "-1 L"\ndisplacement_area = "1 cm^2"\n', encoding="utf-8")
    out = tmp_path / "o" / "lfd.fmu"
    res = cli("fmu", bad, "--out", out)
    chk = cli("check", bad)
    assert res.exit_code == chk.exit_code == 2
    assert res.stderr.strip() == chk.stderr.strip()
    assert res.stderr.startswith("error: ") and "chamber[0].volume" in res.stderr
    assert not out.parent.exists() or list(out.parent.iterdir()) == []


@pytest.mark.parametrize(
    "args, what",
    [(["--fmi", "4"], "--fmi 4"), (["--inputs", "wheel"], "--inputs wheel"), (["--out", "lfd.zip"], "--out lfd.zip")],
)
def test_cli_fmu_bad_options(cli, config_path, tmp_path, args, what):
    full = ["--out", tmp_path / "x.fmu", *args] if args[0] != "--out" else args
    res = cli("fmu", config_path, *full)
    assert res.exit_code == 2 and res.stderr.startswith(f"error: {what}")


# -- a quarter car assembled around the FMU -------------------------------------------------------


def _example():
    """examples/fmu_fmpy.py as a module (its master loop is the one tested)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "examples" / "fmu_fmpy.py"
    spec = importlib.util.spec_from_file_location("fmu_fmpy_example", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_quarter_car_from_the_fmu_matches_vehicle_ride(tmp_path):
    """Body and wheel integrated outside the FMU (RK4, the FMU's force linear across each 1 ms step)
    against ``airspring.vehicle.ride`` (one compiled integration of the whole quarter car) on the
    same synthetic road: body acceleration rms and wheel-load rms within 1 % (the required bound;
    measured 5e-5: the explicit coupling lags by nothing but the FMU's prediction error)."""
    from pathlib import Path

    from airspring.fmu import build_fmu
    from airspring.vehicle import load_quarter_car, ride

    ex = _example()
    car = load_quarter_car(Path(__file__).resolve().parents[1] / "examples" / "quarter_car.toml")
    fmu_path = build_fmu(car.lfd, tmp_path / "qc.fmu")
    road, speed = ex.SineRoad(10.0), 10.0
    t, accel, load = ex.quarter_car_master(fmu_path, car, road, speed, dt=1e-3)
    r = ride(car, road, speed)
    assert len(t) == len(r.time) and np.allclose(t, r.time, atol=1e-9)
    s = r.summary()
    assert np.sqrt(np.mean(accel**2)) == pytest.approx(s["body_accel_rms_m_s2"], rel=1e-2)
    assert np.std(load) / car.static_wheel_load == pytest.approx(s["wheel_load_ratio_rms"], rel=1e-2)
    # and sample by sample: 1 % of the largest body acceleration
    assert np.abs(accel - r.body_accel).max() < 1e-2 * np.abs(r.body_accel).max()


# -- FMI 3.0 (pythonfmu3) ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fmu3_path(model, tmp_path_factory):
    from airspring.fmu import build_fmu

    return build_fmu(model, tmp_path_factory.mktemp("fmu3") / "lfd3.fmu", fmi=3)


def test_fmu3_validates_with_units(fmu3_path):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu3_path)) == []
    md = read_model_description(str(fmu3_path))
    assert md.fmiVersion == "3.0" and md.coSimulation.canGetAndSetFMUstate
    v = {x.name: x for x in md.modelVariables}
    assert (v["time"].causality, v["z"].unit, v["F"].unit, v["p_upper"].unit) == ("independent", "m", "N", "Pa")
    assert (v["valve_0_area"].variability, v["valve_0_area"].unit) == ("tunable", "m2")


@pytest.mark.parametrize("dt", [1e-3, 5e-3])
def test_fmu3_harmonic_matches_simulate(fmu3_path, model, dt):
    """As the FMI 2.0 test: the same slave behind another FMI layer, so the same bound (0.1 %)."""
    t = np.arange(0, 0.4 + dt / 2, dt)
    ref = simulate(model, Harmonic(A, F_HZ), t_out=t)
    r = _run_fmu(fmu3_path, t, *_harmonic_input(t), dt)
    assert np.abs(r["F"] - ref.force).max() < 1e-3 * np.ptp(ref.force)


def test_fmu3_rollback_reproduces_a_step(fmu3_path):
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Slave

    d = extract(str(fmu3_path))
    md = read_model_description(d)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Slave(
        guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="rollback3"
    )
    fmu.instantiate()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.setFloat64([vr["z"], vr["zdot"]], list(_harmonic_input(0.0)))
    fmu.exitInitializationMode()
    dt, t = 1e-3, 0.0
    for _ in range(30):
        fmu.setFloat64([vr["z"], vr["zdot"]], list(_harmonic_input(t)))
        fmu.doStep(t, dt)
        t += dt
    state = fmu.getFMUState()
    blob = fmu.serializeFMUState(state)
    results = []
    for restore in (None, lambda: fmu.setFMUState(state), lambda: fmu.setFMUState(fmu.deserializeFMUState(blob))):
        if restore:
            restore()
        fmu.setFloat64([vr["z"], vr["zdot"]], list(_harmonic_input(t)))
        fmu.doStep(t, dt)
        results.append(fmu.getFloat64([vr["F"], vr["p_upper"], vr["mdot_0"]]))
    fmu.freeFMUState(state)
    fmu.terminate()
    fmu.freeInstance()
    assert results[0] == results[1] == results[2]


def test_fmu3_bad_parameter_is_an_error_not_a_crash(fmu3_path):
    from fmpy import simulate_fmu
    from fmpy.fmi1 import FMICallException

    messages = []
    with pytest.raises(FMICallException, match="fmi3SetFloat64 failed"):
        simulate_fmu(
            str(fmu3_path),
            stop_time=0.01,
            step_size=1e-3,
            start_values={"initial_pressure": -1.0},
            logger=lambda *a: messages.append(a[-1].decode()),
            debug_logging=True,
        )
    assert any("parameter initial_pressure = -1 Pa" in m for m in messages), messages
    r = simulate_fmu(str(fmu3_path), stop_time=0.01, step_size=1e-3, output=["F"])
    assert r["F"][-1] == pytest.approx(6400.0, rel=1e-9)


def test_cli_fmu3_writes_a_valid_fmu(cli, config_path, tmp_path):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    out = tmp_path / "lfd3.fmu"
    res = cli("fmu", config_path, "--out", out, "--fmi", "3")
    assert res.exit_code == 0, res.stderr
    assert validate_fmu(str(out)) == [] and read_model_description(str(out)).fmiVersion == "3.0"


# -- the attachments as inputs ----------------------------------------------------------------------


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmu_attachment_inputs(model, tmp_path, fmi):
    """Inputs x_top, v_top, x_bottom, v_bottom: moving the lower end up by z, or the upper end down
    by z, is the compression z (both runs give the force of the compression FMU to round-off, the
    same arithmetic); F_top = F and F_bottom = -F."""
    from fmpy import simulate_fmu

    from airspring.fmu import build_fmu

    path = build_fmu(model, tmp_path / "att.fmu", fmi=fmi, inputs="attachments")
    dt = 1e-3
    t = np.arange(0, 0.2 + dt / 2, dt)
    z, zdot = _harmonic_input(t)
    zero = np.zeros_like(t)
    ref = simulate(model, Harmonic(A, F_HZ), t_out=t)
    runs = []
    for xt, vt, xb, vb in ((zero, zero, z, zdot), (-z + 1e-3, -zdot, zero, zero)):
        sig = np.array(
            list(zip(t, xt, vt, xb, vb)),
            dtype=[("time", float), ("x_top", float), ("v_top", float), ("x_bottom", float), ("v_bottom", float)],
        )
        offset = 1e-3 if xt[0] != 0 else 0.0  # the second run: z_offset cancels x_top's shift
        runs.append(
            simulate_fmu(
                str(path),
                stop_time=0.2,
                step_size=dt,
                output_interval=dt,
                input=sig,
                start_values={"z_offset": offset} if offset else {},
                output=["F", "F_top", "F_bottom"],
            )
        )
    for r in runs:
        assert np.abs(r["F"] - ref.force).max() < 1e-3 * np.ptp(ref.force)
        assert np.array_equal(r["F_top"], r["F"]) and np.array_equal(r["F_bottom"], -r["F"])
    assert np.abs(runs[0]["F"] - runs[1]["F"]).max() < 1e-9 * np.ptp(ref.force)


def test_an_fmu_of_the_conduction_law_is_refused_naming_it(tmp_path, cli):
    # the FMU's runtime loads no scipy (a C host), with which the conduction law's realization is fitted: refused
    # before anything is written, one error line naming the kind
    out = tmp_path / "c.fmu"
    r = cli("fmu", "examples/lfd_2chamber_conduction.toml", "--out", out)
    assert r.exit_code == 2 and r.stderr.count("error:") == 1 and "'conduction'" in r.stderr, r.stderr
    assert not out.exists()


# -- a valve's area as an input ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def area_fmu_path(model, tmp_path_factory):
    """The FMU of the model with valve 0's area as an input ``valve0_area``."""
    from airspring.fmu import build_fmu

    return build_fmu(model, tmp_path_factory.mktemp("fmu_area") / "lfd_area.fmu", area_inputs=(0,))


def _run_with_area(fmu_path, t, area, dt):
    from fmpy import simulate_fmu

    z, zdot = _harmonic_input(t)
    sig = np.array(
        list(zip(t, z, zdot, area)), dtype=[("time", float), ("z", float), ("zdot", float), ("valve0_area", float)]
    )
    return simulate_fmu(
        str(fmu_path), stop_time=float(t[-1]), step_size=dt, output_interval=dt, input=sig, output=["F", "mdot_0"]
    )


def test_the_area_input_is_declared_in_m2_with_the_configured_start(area_fmu_path):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(area_fmu_path)) == []
    v = {x.name: x for x in read_model_description(str(area_fmu_path)).modelVariables}
    assert (v["valve0_area"].causality, v["valve0_area"].unit, float(v["valve0_area"].start)) == ("input", "m2", 4e-6)
    assert "m2" in v["valve0_area"].description
    assert "valve_0_area" not in v  # the input replaces the tunable parameter of the same area


def test_the_area_input_held_at_the_configured_area_is_the_fmu_without_it(area_fmu_path, fmu_path):
    """FMPy sets every input every step; an unchanged area changes nothing: bit for bit the FMU without the input."""
    dt = 1e-3
    t = np.arange(0, 0.2 + dt / 2, dt)
    held = _run_with_area(area_fmu_path, t, np.full_like(t, 4e-6), dt)
    plain = _run_fmu(fmu_path, t, *_harmonic_input(t), dt, output=("F", "mdot_0"))
    assert np.array_equal(held["F"], plain["F"]) and np.array_equal(held["mdot_0"], plain["mdot_0"])


def test_a_step_of_the_area_input_gives_the_library_run_with_that_area(area_fmu_path, model):
    """The host closes the valve to 0.5 mm^2 at 100 ms (the input at a communication point holds over the step
    that starts there). Reference: the library's one integration of the model whose valve follows that area
    (an area schedule stepping from 4 to 0.5 mm^2 over 1 us at 100 ms: the ramp's width moves the flow by
    ~1e-5 of a step's). Bound: the harmonic FMU test's 0.1 % of the force range at 1 ms (the FMU's prediction
    error of the motion; measured 3.5e-6); the step itself moves the force by 27 % of its range."""
    dt, t1, a0, a1 = 1e-3, 0.1, 4e-6, 0.5e-6
    t = np.arange(0, 0.3 + dt / 2, dt)
    r = _run_with_area(area_fmu_path, t, np.where(t < t1 - dt / 2, a0, a1), dt)
    valve = model.valves[0]
    stepped = model.replace(valves=[valve.__class__(between=valve.between, schedule=((t1, t1 + 1e-6), (a0, a1)))])
    ref = simulate(stepped, Harmonic(A, F_HZ), t_out=t)
    plain = simulate(model, Harmonic(A, F_HZ), t_out=t)
    assert np.abs(r["F"] - ref.force).max() < 1e-3 * np.ptp(ref.force)
    assert np.abs(ref.force - plain.force).max() > 20 * 1e-3 * np.ptp(ref.force)  # the step is seen, not noise
    before = t < t1 - dt / 2
    assert np.abs(r["F"][before] - plain.force[before]).max() < 1e-3 * np.ptp(ref.force)


@pytest.mark.parametrize(
    "index, base, what",
    [("3", None, "expected 0, the LFD's only valve"), ("0", "linear", "valve 0 is a 'linear' valve")],
)
def test_a_bad_area_input_is_refused(cli, config_path, tmp_path, index, base, what):
    """An index out of range or a valve that is no orifice: one error line naming --area-input, exit 2, no file."""
    path = config_path
    if base == "linear":
        path = tmp_path / "linear.toml"
        path.write_text(
            config_path.read_text().replace(
                'kind = "orifice"\narea = "4 mm^2"', 'kind = "linear"\nconductance = "1e-8 kg/(s*Pa)"'
            ),
            encoding="utf-8",
        )
    out = tmp_path / "o" / "x.fmu"
    res = cli("fmu", path, "--area-input", index, "--out", out)
    lines = res.stderr.strip().splitlines()
    assert res.exit_code == 2 and len(lines) == 1, res.stderr
    assert lines[0].startswith(f"error: --area-input {index}: ") and what in lines[0], lines[0]
    assert not out.exists()


def test_build_fmu_refuses_a_bad_area_input(model, tmp_path):
    from airspring.fmu import build_fmu

    with pytest.raises(ValueError, match="area_inputs: 1: expected 0"):
        build_fmu(model, tmp_path / "x.fmu", area_inputs=(1,))
    assert not (tmp_path / "x.fmu").exists()


def test_fmu3_takes_the_area_input(model, tmp_path):
    """FMI 3.0: the same input, and held at the configured area the same force as the FMI 2.0 FMU without it
    (the same arithmetic; both run through FMPy)."""
    from fmpy import read_model_description

    from airspring.fmu import build_fmu

    path = build_fmu(model, tmp_path / "a3.fmu", fmi=3, area_inputs=(0,))
    v = {x.name: x for x in read_model_description(str(path)).modelVariables}
    assert (v["valve0_area"].causality, v["valve0_area"].unit, float(v["valve0_area"].start)) == ("input", "m2", 4e-6)
    dt = 1e-3
    t = np.arange(0, 0.1 + dt / 2, dt)
    r = _run_with_area(path, t, np.full_like(t, 4e-6), dt)
    ref = simulate(model, Harmonic(A, F_HZ), t_out=t)
    assert np.abs(r["F"] - ref.force).max() < 1e-3 * np.ptp(ref.force)
