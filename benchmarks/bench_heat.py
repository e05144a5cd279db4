"""The conduction law's periodic states against its closed form (docs/model.md, section 3).

    python benchmarks/bench_heat.py

A closed chamber (1.5 L, 200 cm^2, 800 cm^2 of wall, 9 bar, still air lambda = 0.026 W/(m K)) at 0.01 mm from
1e-4 to 30 Hz, per geometry: the relative deviation of c_dyn and of the loss angle of the periodic state from
kappa p0 A^2 / (V0 (1 + (kappa - 1) G)), and the loss angle itself. Prints a markdown table.
"""

from __future__ import annotations

import numpy as np

import airspring as asp
from airspring.physics.heat import GEOMETRIES, mean_temperature_response

V, A, AW, P0, T0, LAMBDA = 1.5e-3, 0.02, 0.08, 9e5, 293.15, 0.026


def main() -> int:
    print("| geometry | f Hz | loss angle deg (closed form) | c_dyn deviation | loss angle deviation |")
    print("|---|---|---|---|---|")
    for geometry in GEOMETRIES:
        model = asp.LFD(
            chambers=[asp.Chamber("c", V, A, A, AW)],
            initial_pressure=P0,
            ambient_pressure=1e5,
            initial_temperature=T0,
            ambient_temperature=T0,
            heat_transfer=asp.ConductionHeatTransfer(LAMBDA, geometry),
        )
        g = model.gas
        a = LAMBDA / (P0 / (g.gas_constant * T0) * g.kappa * g.cv)
        ell = GEOMETRIES[geometry][0] * V / AW
        for f in (1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0, 30.0):
            G = mean_temperature_response(2j * np.pi * f * ell**2 / a, geometry)
            k = g.kappa * P0 * A * A / (V * (1 + (g.kappa - 1) * G))
            r = asp.characterize(model, 1e-5, f)
            print(
                f"| {geometry} | {f:g} | {np.degrees(np.angle(k)):.3f} | {r.cdyn / abs(k) - 1:+.1e} | "
                f"{r.loss_angle / np.angle(k) - 1:+.1e} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
