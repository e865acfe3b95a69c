"""Refusals before simulating: each check on its own, each naming its field.

- a path that comes within the singularity margin (its sampled path, not only its waypoints);
- a path whose joint speeds exceed the velocity limits;
- gains that cannot be stable at the control period (the task loop's K T² + 2 D T < 4 and
  D T < 2, the estimator's K_I T < 2).
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from nsimp_drake.cli import main
from nsimp_drake.control.gains import NullSpaceImpedanceGains, check_discrete_stability
from nsimp_drake.experiments.diagram import make_diagram
from nsimp_drake.experiments.scenario import load_scenario
from nsimp_drake.validation import FieldError


def refusal(path, overrides: str | None = None) -> FieldError:
    with pytest.raises(FieldError) as caught:
        make_diagram(load_scenario(path, overrides))
    return caught.value


def test_a_path_to_a_singularity_is_refused_with_its_time_pose_and_margin(diagrams_dir):
    """diagrams/singular_path.yaml with the check on (the default margin, 0.1)."""
    error = refusal(diagrams_dir / "singular_path.yaml", "checks: {singularity_margin: 0.1}")
    assert error.path == "trajectory"
    text = str(error)
    assert "checks.singularity_margin" in text and ">= 0.1" in text
    assert "got σ_min = 0.09884 at t = 2.290 s" in text
    assert "p_WE = [0.6539, 0.1812, 0.9965] m" in text
    # At the singular point itself σ_min is the damped IK's rounding: 4.07e-07 from numpy on
    # the plant, 4.11e-07 from the compiled IK. Both say the path reaches the singularity.
    lowest = re.search(r"σ_min falls to (\S+) at t = 5\.500 s\)", text)
    assert lowest is not None and float(lowest.group(1)) < 1e-6, text


def test_the_singularity_margin_check_reads_the_sampled_path(diagrams_dir):
    """Between the waypoints too: the seed benchmark passes at 0.1, and at 0.19 it is refused
    at a time between two waypoints (not at a corner, where the hand is at one)."""
    path = diagrams_dir / "seed_benchmark.yaml"
    make_diagram(load_scenario(path, "{duration_s: 6.5, checks: {singularity_margin: 0.1}}"))
    error = refusal(path, "{duration_s: 6.5, checks: {singularity_margin: 0.19}}")
    corner_times = 0.5 + 1.7 * np.arange(8)
    time_s = float(str(error).split("at t = ")[1].split(" s")[0])  # where it enters the margin
    assert np.min(np.abs(corner_times - time_s)) > 0.05


def test_a_path_too_fast_for_the_joints_is_refused(diagrams_dir):
    """The seed benchmark's path at 1.55 s per move instead of 1.7 s drives joint 4 past its
    velocity limit (1.309 rad/s); at 1.7 s it stays within 93 %."""
    error = refusal(diagrams_dir / "seed_benchmark.yaml", "trajectory: {segment_duration_s: 1.55}")
    assert error.path == "trajectory"
    text = str(error)
    assert "got iiwa_joint_4 at 102.2 % of its limit (1.338 rad/s against 1.309 rad/s" in text
    assert "checks.joint_velocity_fraction" in text
    error = refusal(diagrams_dir / "seed_benchmark.yaml",
                    "{duration_s: 6.5, checks: {joint_velocity_fraction: 0.9}}")
    assert "within 90 % of" in str(error) and "got iiwa_joint_4 at 9" in str(error)


@pytest.mark.parametrize("gains, period, field, bound", [
    ({"K_p": [1e9], "K_o": [1e9]}, 1e-3, "K_p", "K T² = 1000"),
    ({}, 0.05, "K_p", "controller.period_s T = 0.05 s"),
    ({"D_o": [2500.0]}, 1e-3, "D_o", "D T = 2.5"),
    ({"K_I": [2500.0]}, 1e-3, "K_I", "K_I T = 2.5"),
])
def test_gains_that_cannot_be_stable_at_the_period_are_refused(gains, period, field, bound):
    with pytest.raises(FieldError) as caught:
        check_discrete_stability(NullSpaceImpedanceGains(**gains), 7, 6, period)
    assert caught.value.path == f"controller.gains.{field}"
    assert bound in str(caught.value)


def test_the_stability_bound_is_the_discrete_loop_s():
    """Just inside the bound passes, just outside is refused: for one axis ë + D ė + K e = 0
    stepped by semi-implicit Euler, K T² + 2 D T = 4 puts a pole on z = −1."""
    T, D = 1e-3, 30.0
    K = (4.0 - 2.0 * D * T) / T**2
    check_discrete_stability(NullSpaceImpedanceGains(K_p=[0.999 * K], D_p=[D]), 7, 6, T)
    with pytest.raises(FieldError):
        check_discrete_stability(NullSpaceImpedanceGains(K_p=[1.001 * K], D_p=[D]), 7, 6, T)
    A = np.array([[1 - K * T * T, T * (1 - D * T)], [-K * T, 1 - D * T]])
    assert np.max(np.abs(np.linalg.eigvals(A))) == pytest.approx(1.0, abs=1e-6)
    # The estimator: γ_(k+1) = (1 − K_I T) γ_k, so off needs no bound.
    check_discrete_stability(NullSpaceImpedanceGains(K_I=[2500.0]), 7, 6, T,
                             estimator_integrates=False)


@pytest.mark.parametrize("overrides", [
    "controller: {gains: {K_p: [1.0e9], K_o: [1.0e9]}}",
    "{plant: {time_step_s: 0.05}, controller: {period_s: 0.05}}",
])
def test_cli_refuses_abusive_gains_and_periods_with_exit_2(tmp_path, capsys, diagrams_dir,
                                                          overrides):
    out = tmp_path / "run"
    assert main(["run", str(diagrams_dir / "seed_benchmark.yaml"), "--out", str(out), "--set",
                 overrides]) == 2
    message = capsys.readouterr().err
    assert "controller.gains.K_p must be <" in message and "stable discrete task loop" in message
    assert not (out / "metrics.json").exists()
