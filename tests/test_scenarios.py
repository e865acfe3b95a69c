"""Every scenario file runs, the CLI writes what it promises, and bad input is refused clearly."""

import json
from pathlib import Path

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load
from pydrake.math import RigidTransform

from nsimp_drake.cli import main
from nsimp_drake.cli.run import run_scenario_file
from nsimp_drake.experiments.diagram import make_controller, make_diagram
from nsimp_drake.experiments.scenario import Scenario, load_scenario, shorten
from nsimp_drake.experiments.simulation import simulate
from nsimp_drake.tasks.trajectories import HoldPoseConfig
from nsimp_drake.validation import FieldError

ALL_DIAGRAMS = sorted((Path(__file__).resolve().parents[1] / "diagrams").glob("*.yaml"))
# Comparison files (with controller variants) run in tests/test_comparison.py, sweep files
# (with bases) in tests/test_sweep.py.
DIAGRAMS = [p for p in ALL_DIAGRAMS
            if not {"variants", "bases"} & set(yaml_load(filename=str(p)))]
REQUIRED_METRICS = ("rms_position_error_m", "peak_position_error_m", "rms_orientation_error_rad",
                    "settling_time_s", "max_ee_deviation_during_disturbance_m",
                    "max_nullspace_deflection_rad", "realtime_factor")


@pytest.mark.parametrize("path", DIAGRAMS, ids=[p.stem for p in DIAGRAMS])
def test_every_scenario_file_runs_shortened(path):
    # shorten(), not "duration_s: 1.0" in the YAML: a disturbance after the end is refused
    # there, while shorten() leaves it out and says so.
    scenario = load_scenario(path, overrides="metrics_start_s: 0.2")
    shorten(scenario, 1.0)
    log, _ = simulate(scenario)
    assert log.t[-1] == pytest.approx(1.0)
    assert np.all(np.isfinite(log.q)) and np.all(np.isfinite(log.tau))
    # Whatever the scenario, a second of it must not lose the hand.
    assert np.max(log.position_error_norm()) < 0.01


def test_run_writes_metrics_logs_plots_and_graphviz(tmp_path, diagrams_dir):
    metrics = run_scenario_file(diagrams_dir / "collision.yaml", tmp_path, duration_s=2.5,
                                graphviz=True)
    written = json.loads((tmp_path / "metrics.json").read_text())
    for key in REQUIRED_METRICS:
        assert key in written
    assert written["rms_position_error_m"] == pytest.approx(metrics["rms_position_error_m"])
    assert written["settling_time_s"] is not None
    with np.load(tmp_path / "log.npz") as data:
        assert data["q"].shape[1] == 7
    for name in ("position_error.png", "orientation_error.png", "joint_torques.png", "nullspace.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    assert "controller" in (tmp_path / "diagram.dot").read_text()
    assert (tmp_path / "recording.html").stat().st_size > 1_000_000
    rerun = load_scenario(tmp_path / "scenario.yaml")
    assert rerun.duration_s == 2.5


def test_cli_reports_bad_input_and_exits_nonzero(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nunknown_key: 3\n")
    assert main(["run", str(bad), "--out", str(tmp_path / "out")]) == 2
    assert "unknown_key" in capsys.readouterr().err


def test_unknown_keys_are_an_error(tmp_path):
    path = tmp_path / "typo.yaml"
    path.write_text("controller:\n  gains:\n    K_pp: [1.0]\n")
    with pytest.raises(FieldError, match=r"typo\.yaml:3:5: controller\.gains\.K_pp must be one of "
                       r"the fields .*, got 'K_pp' \(unknown field\)"):
        load_scenario(path)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda s: setattr(s.controller.gains, "K_q", [40.0, -1.0, 40, 40, 40, 40, 40]),
         r"controller\.gains\.K_q\[1\] must be a number > 0, got -1\.0"),
        (lambda s: setattr(s.controller.gains, "D_p", [30.0, 30.0]), r"controller\.gains\.D_p must be a list of 1 or 3 finite numbers > 0, got \[30\.0, 30\.0\]"),
        (lambda s: setattr(s.controller.gains, "D_nu", [5.0, 5.0]), r"controller\.gains\.D_nu must be a list of 1 finite number > 0, got \[5\.0, 5\.0\]"),
        (lambda s: setattr(s.controller, "estimator", "kalman"), r"controller.estimator must be one of"),
        (lambda s: setattr(s, "q0", [0.0] * 6), r"q0 must be a list of 7 finite numbers \[rad\], got \[0\.0, 0\.0, 0\.0, 0\.0, 0\.0, 0\.0\]"),
        (lambda s: setattr(s, "q0", [0.0, 2.5, 0, 0, 0, 0, 0]), r"q0\[1\] must be a number in \[-2\.0944, 2\.0944\] \[rad\], got 2\.5"),
        (lambda s: setattr(s.controller, "period_s", 2e-3), r"controller\.period_s must be equal to plant\.time_step_s = 0\.001 s .*, got 0\.002"),
        (lambda s: setattr(s, "metrics_start_s", 50.0), r"metrics_start_s must be a number in \[0, 2\) \[s\], got 50"),
        (lambda s: setattr(s.plant.payload, "mass_kg", -2.0), r"payload.mass_kg must be"),
    ],
)
def test_invalid_scenarios_are_refused_with_the_field_named(change, message):
    scenario = Scenario(trajectory=HoldPoseConfig(), duration_s=2.0)
    change(scenario)
    with pytest.raises(ValueError, match=message):
        make_diagram(scenario)


def test_unreachable_pose_is_refused():
    scenario = Scenario(trajectory=HoldPoseConfig(position_offset_W=[1.5, 0.0, 0.0]), duration_s=2.0)
    with pytest.raises(ValueError, match=r"trajectory must be a path of poses the arm reaches .*, got pose 0 at p_WE = .* \(unreachable\)"):
        make_diagram(scenario)


def test_nan_in_the_state_is_refused():
    scenario = Scenario(trajectory=HoldPoseConfig(), duration_s=2.0)
    q0 = scenario.initial_posture()
    controller = make_controller(scenario, q0)
    context = controller.CreateDefaultContext()
    v = np.zeros(7)
    v[3] = np.nan
    controller.GetInputPort("estimated_state").FixValue(context, np.concatenate((q0, v)))
    controller.GetInputPort("X_WE_desired").FixValue(context, RigidTransform())
    for name in ("V_WE_desired", "A_WE_desired"):
        controller.GetInputPort(name).FixValue(context, np.zeros(6))
    controller.GetInputPort("q_desired").FixValue(context, q0)
    with pytest.raises(ValueError, match=r"estimated_state holds NaN"):
        controller.GetOutputPort("tau").Eval(context)


@pytest.mark.parametrize("name, speed_fraction, margin_rad", [
    ("seed_benchmark", 0.95, 0.1),  # the iiwa: within 93 % of its speed limits, 0.12 rad
    ("panda_benchmark", 0.6, 0.45),  # the Panda: within 55 %, 0.5 rad
])
def test_benchmark_path_respects_the_arm_joint_limits(diagrams_dir, name, speed_fraction, margin_rad):
    """The benchmark's path is one the real arm can follow: joint positions and speeds in range."""
    from nsimp_drake.controllers.configs import JointReferenceConfig
    from nsimp_drake.controllers.joint_reference import make_joint_reference
    from nsimp_drake.experiments.diagram import make_plant_dynamics
    from nsimp_drake.tasks.trajectories import make_trajectory

    scenario = load_scenario(diagrams_dir / f"{name}.yaml")
    dynamics = make_plant_dynamics(scenario)
    q0 = scenario.initial_posture()
    trajectory = make_trajectory(scenario.trajectory, dynamics.pose(q0))
    assert trajectory.peak_linear_speed() >= 0.3
    assert trajectory.end_time() >= 10.0
    reference = make_joint_reference(trajectory, dynamics, q0, scenario.preferred_posture(),
                                     JointReferenceConfig(step_s=2e-3), end_time=trajectory.end_time())
    plant = dynamics.plant
    velocity_limits = plant.GetVelocityUpperLimits()
    assert np.all(np.abs(reference.v_knots).max(axis=0) < speed_fraction * velocity_limits)
    margin = np.minimum(reference.q_knots - plant.GetPositionLowerLimits(),
                        plant.GetPositionUpperLimits() - reference.q_knots)
    assert margin.min() > margin_rad
