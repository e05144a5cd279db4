"""The warm-started chain of frequencies (analysis/sweep.warm_chain) with a stand-in for the shooting.

The stand-in "converges" at f when its guess stands for a frequency within 10 % of f, from rest only
below 1.5 Hz. Its state is f^8 (a state that moves fast along frequency: the secant prediction in
log f overshoots), so a large step misses where smaller ones arrive. So every behaviour of the chain is checked by
counting: the points approached in smaller steps, the chain's first point approached backward, and the points not
approached again.
"""

import numpy as np
import pytest

from airspring.analysis.sweep import SUBSTEPS, warm_chain


class Standin:
    def __init__(self, jenkins_repeat=True, thermal_case=None):
        self.calls = []
        self.jenkins_repeat, self.thermal_case = jenkins_repeat, thermal_case

    def __call__(self, f, x_guess):
        self.calls.append(f)
        ok = (f < 1.5) if x_guess is None else abs(float(x_guess[0]) ** 0.125 / f - 1) < 0.1
        row = {"converged": ok, "valid": ok, "jenkins_repeat": self.jenkins_repeat or ok}
        if self.thermal_case and not ok:
            row["thermal_case"] = self.thermal_case
        return row, (np.array([f**8, 1.0]) if ok else None)  # positive, as masses are


def _chain(solve, freqs):
    return warm_chain(solve, freqs, 2, lambda f: {"frequency_hz": f})


def test_a_point_the_prediction_misses_is_reached_in_smaller_steps():
    solve = Standin()
    rows = _chain(solve, [1.0, 1.05, 1.4])  # 1.05 -> 1.4 is 33 %: 3 steps of ~7.5 % reach it
    assert [r["converged"] for r in rows] == [True, True, True]
    assert [r["substeps"] for r in rows] == [0, 0, SUBSTEPS[0]]
    assert len(solve.calls) == 3 + SUBSTEPS[0] + 1  # the three, the intermediate points, the miss again


def test_the_second_refinement_and_a_point_beyond_reach():
    solve = Standin()
    rows = _chain(solve, [1.0, 2.0, 30.0])  # 1 -> 2: 3 steps of 19 % miss, 9 of 7 % reach it; 2 -> 30 not
    assert [r["converged"] for r in rows] == [True, True, False]
    assert [r["substeps"] for r in rows] == [0, SUBSTEPS[1], 0]


def test_the_first_point_of_a_chain_is_approached_from_the_next():
    # a sweep down: 1.6 Hz fails from rest, 1.4 converges, then 1.6 is approached from it (3 steps of 3.4 %)
    rows = _chain(Standin(), [1.6, 1.4])
    assert [r["converged"] for r in rows] == [True, True] and rows[0]["substeps"] == SUBSTEPS[0]
    # from 1.0 Hz the first step of the 3 (12 %) misses, 9 steps of 4.8 % arrive
    rows = _chain(Standin(), [1.6, 1.0])
    assert [r["converged"] for r in rows] == [True, True] and rows[0]["substeps"] == SUBSTEPS[1]


@pytest.mark.parametrize("kw", [{"jenkins_repeat": False}, {"thermal_case": "runaway"}])
def test_no_approach_where_smaller_steps_cannot_help(kw):
    # the Jenkins histories did not repeat (the shooting itself converged), or the thermal balance found no state
    solve = Standin(**kw)
    rows = _chain(solve, [1.0, 1.4])
    assert [r["converged"] for r in rows] == [True, False] and rows[1]["substeps"] == 0
    assert solve.calls == [1.0, 1.4]


class TwoBranches:
    """An upper branch 2 exp(5 (f - 1)) that ends at a fold at 1.5 Hz, and a lower branch 1; the stand-in's
    Newton reaches the upper branch from a guess within 12 % of it, else the lower one."""

    def __init__(self):
        self.calls = []

    def __call__(self, f, x_guess):
        self.calls.append(f)
        up = 2 * np.exp(5 * (f - 1))
        on_upper = f <= 1.5 and (x_guess is None or abs(float(x_guess[0]) / up - 1) < 0.12)
        return {"converged": True, "valid": True}, np.array([up if on_upper else 1.0, 1.0])


def test_a_point_that_left_the_branch_is_approached_again():
    # 1.04 -> 1.2 Hz: the secant prediction (4.13) misses the upper branch (5.44) by 24 % and the direct
    # step lands on the lower one, a jump (its miss is 4.5x the predicted change); three steps of 3.6 %
    # stay on the upper branch
    solve = TwoBranches()
    rows = _chain(solve, [1.0, 1.02, 1.04, 1.2])
    assert [r["substeps"] for r in rows] == [0, 0, 0, SUBSTEPS[0]]
    assert len(solve.calls) == 4 + SUBSTEPS[0] + 1


def test_a_sweep_follows_its_branch_to_the_fold():
    from airspring.analysis.sweep import _jumped

    solve = TwoBranches()

    def with_state(f, guess):  # the state into the row, to read the branch off the table
        row, x = solve(f, guess)
        return {**row, "x": float(x[0])}, x

    freqs = [1.0, 1.02, 1.04, 1.2, 1.3, 1.45, 1.6]
    x = [r["x"] for r in _chain(with_state, freqs)]
    assert x[:6] == pytest.approx([2 * np.exp(5 * (f - 1)) for f in freqs[:6]])  # the upper branch to 1.45 Hz
    assert x[6] == 1.0  # past the fold only the lower branch is left
    # a smooth step (miss 0.4 % of the state, a twentieth of the predicted change) is no jump
    assert not _jumped(
        [(0.0, np.array([2.0, 1.0])), (0.1, np.array([2.2, 1.0]))], np.array([2.4, 1.0]), np.array([2.41, 1.0]), 2
    )
