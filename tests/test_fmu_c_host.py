"""The FMU in a host that is not Python: its runtime imports numpy but no scipy, and the C example exits 0.

``examples/fmu_c_host.c`` (plain C, ``dlopen``) runs the FMU of the reference LFD: 100 steps of 1 ms
under z = 3 mm sin(2 pi 5 Hz t), printing the force every 25 steps. The reference for its numbers is
the same protocol driven through FMPy in this process (where scipy is loaded): the runtime without
scipy must give the same forces.
"""

import json
import math
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

import airspring

ROOT = Path(__file__).resolve().parents[1]
SRC = Path(airspring.__file__).resolve().parents[1]  # this tree's airspring, ahead of any installed one
A, F_HZ, DT, STEPS = 3e-3, 5.0, 1e-3, 100  # the C example's input
W = 2 * math.pi * F_HZ


@pytest.fixture(scope="module")
def fmu_dir(tmp_path_factory):
    """The FMU of examples/lfd_2chamber.toml, built and unzipped (as the C example's recipe does)."""
    from airspring.fmu import build_fmu

    tmp = tmp_path_factory.mktemp("c_host")
    path = build_fmu(airspring.load_config(ROOT / "examples" / "lfd_2chamber.toml"), tmp / "lfd.fmu")
    out = tmp / "lfd"
    with zipfile.ZipFile(path) as z:
        z.extractall(out)
    return out


def _guid(fmu_dir):
    text = (fmu_dir / "modelDescription.xml").read_text(encoding="utf-8")
    return text.split('guid="', 1)[1].split('"', 1)[0]


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    return env


def _fmpy_forces(fmu_dir):
    """The C example's protocol through FMPy in this process: the force after steps 25, 50, 75, 100 [N]."""
    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu_dir))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    assert (vr["z"], vr["zdot"], vr["F"]) == (0, 1, 2)  # the references the C example uses
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=str(fmu_dir),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="reference",
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([0, 1], [0.0, A * W])
    fmu.exitInitializationMode()
    forces = []
    for k in range(STEPS):
        t = k * DT
        fmu.setReal([0, 1], [A * math.sin(W * t), A * W * math.cos(W * t)])
        fmu.doStep(t, DT)
        if k % 25 == 24:
            forces.append(fmu.getReal([2])[0])
    fmu.terminate()
    fmu.freeInstance()
    return forces


RUNTIME = """
import json, math, sys
sys.path.insert(0, sys.argv[1])
import airspring_lfd_fmi2_compression as script
s = script.AirspringLFD(instance_name="lfd", resources=sys.argv[1], visible=False, logger=None)
s.setup_experiment(0.0)
s.exit_initialization_mode()
a, w = 3e-3, 2 * math.pi * 5.0
for k in range(10):
    t = k * 1e-3
    s.set_real([0, 1], [a * math.sin(w * t), a * w * math.cos(w * t)])
    s.do_step(t, 1e-3)
print(json.dumps({"scipy": sorted(m for m in sys.modules if m.split(".")[0] == "scipy"),
                  "numpy": "numpy" in sys.modules, "force": s.get_real([2])[0]}))
"""


def test_fmu_runtime_imports_numpy_but_no_scipy(fmu_dir):
    # a fresh interpreter runs the FMU's own script as pythonfmu's binary does (instantiate, 10 steps):
    # numba and pint probe for scipy on their import; the runtime keeps it out (fmu.core.scipy_hidden)
    out = subprocess.run(
        [sys.executable, "-c", RUNTIME, str(fmu_dir / "resources")],
        capture_output=True,
        text=True,
        env=_env(),
        timeout=600,
    )
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["scipy"] == [] and got["numpy"]
    assert math.isfinite(got["force"]) and got["force"] > 0  # 9 bar on 80 cm^2 net: about 6.4 kN


def _c_compiler():
    return shutil.which("gcc") or shutil.which("cc")


def _libpython():
    libdir, name = sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("LDLIBRARY")
    path = Path(libdir or "") / (name or "")
    return path if name and name.endswith(".so") and path.is_file() else None


@pytest.mark.skipif(_c_compiler() is None, reason="no C compiler (gcc or cc) installed: the C host cannot be built")
@pytest.mark.skipif(
    _libpython() is None,
    reason="this Python has no shared libpython (built without --enable-shared): a C host cannot load the FMU's Python",
)
def test_c_host_runs_the_fmu_and_exits_0(fmu_dir, tmp_path):
    import fmpy

    exe = tmp_path / "fmu_c_host"
    headers = Path(fmpy.__file__).parent / "c-code"
    build = subprocess.run(
        [_c_compiler(), "-o", str(exe), str(ROOT / "examples" / "fmu_c_host.c"), f"-I{headers}", "-ldl", "-lm"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert build.returncode == 0, build.stderr
    env = _env()
    env["LD_PRELOAD"] = str(_libpython())
    run = subprocess.run(
        [str(exe), str(fmu_dir.resolve()), _guid(fmu_dir)], capture_output=True, text=True, env=env, timeout=600
    )
    # exit status 0: no abort at the exit of the process (scipy's bundled gfortran runtime is never loaded)
    assert run.returncode == 0, (run.returncode, run.stdout, run.stderr)
    lines = run.stdout.strip().splitlines()
    assert lines[-1] == "done"
    forces = [float(x.split("F =")[1].split()[0]) for x in lines if "F =" in x]
    # the same forces as FMPy in this process, where scipy is loaded: to the 1e-6 N the example prints
    assert forces == pytest.approx(_fmpy_forces(fmu_dir), abs=1e-6)
    assert len(forces) == 4
