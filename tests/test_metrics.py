"""Tests for nsimp_drake.experiments.run_log, nsimp_drake.experiments.metrics and nsimp_drake.viz.plotting on synthetic logs."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.image import imread

from nsimp_drake.experiments.disturbance_metrics import nullspace_displacement
from nsimp_drake.experiments.metrics import (
    compute_metrics,
    metric_definitions,
    write_metrics_json,
)
from nsimp_drake.experiments.run_log import DisturbanceWindow, RunLog
from nsimp_drake.viz.plotting import PLOT_FILE_NAMES, plot_run

DT = 1e-3  # Control period of the synthetic logs [s].
DIRECTION = np.array([2.0, -1.0, 2.0]) / 3.0  # Unit vector carrying the position error.


def make_log(
    t: np.ndarray,
    position_error_m: np.ndarray,
    *,
    m: int = 6,
    n: int = 7,
    rotation_angle_rad: np.ndarray | None = None,
    nu: np.ndarray | None = None,
    tau: np.ndarray | None = None,
    disturbances: list[DisturbanceWindow] | None = None,
    wall_time_s: float = 1.0,
    name: str = "synthetic",
    quat_WE: np.ndarray | None = None,
    velocity_limits: np.ndarray | None = None,
) -> RunLog:
    """A consistent log whose ‖e_p‖ is ``position_error_m`` and rotation error ``rotation_angle_rad``."""
    N = t.size
    rng = np.random.default_rng(0)
    e_t = np.zeros((N, m))
    e_t[:, :3] = position_error_m[:, None] * DIRECTION
    if m == 6 and rotation_angle_rad is not None:
        axis = np.array([0.0, 0.6, 0.8])
        e_t[:, 3:6] = 2.0 * np.sin(rotation_angle_rad / 2.0)[:, None] * axis
    p_WE_desired = np.column_stack([0.5 + 0.1 * np.sin(t), 0.1 * np.cos(t), 0.4 + 0 * t])
    return RunLog(
        scenario_name=name,
        t=t,
        q=rng.normal(size=(N, n)),
        v=rng.normal(size=(N, n)),
        tau=tau if tau is not None else np.outer(np.sin(3 * t), np.arange(1, n + 1)),
        gamma=rng.normal(size=(N, n)),
        e_t=e_t,
        e_v=rng.normal(size=(N, m)),
        nu=nu if nu is not None else np.zeros((N, n - m)),
        p_WE=p_WE_desired - e_t[:, :3],
        p_WE_desired=p_WE_desired,
        q_desired=np.linspace(-1.0, 1.0, n),
        disturbances=disturbances if disturbances is not None else [],
        wall_time_s=wall_time_s,
        quat_WE=quat_WE,
        velocity_limits=velocity_limits,
    )


def turning_quaternions(angle_rad: np.ndarray, axis=(0.0, 0.6, 0.8)) -> np.ndarray:
    """(N, 4) [w, x, y, z] of R0 · R(axis, angle(t)) for a fixed, arbitrary R0: a hand that
    turns by angle(t) from its start. Every other sample has its sign flipped (the same
    rotation: the double cover)."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    q_turn = np.column_stack((np.cos(angle_rad / 2.0), np.sin(angle_rad / 2.0)[:, None] * axis))
    w0, v0 = math.cos(0.35), math.sin(0.35) * np.array([1.0, -2.0, 2.0]) / 3.0
    w = w0 * q_turn[:, 0] - q_turn[:, 1:] @ v0
    v = w0 * q_turn[:, 1:] + np.outer(q_turn[:, 0], v0) + np.cross(v0, q_turn[:, 1:])
    q = np.column_stack((w, v))
    q[1::2] *= -1.0
    return q


def time_grid(duration_s: float) -> np.ndarray:
    return np.arange(int(round(duration_s / DT)) + 1) * DT


def decaying_pulse_log(baseline_m: float, *, duration_s: float = 4.0, tau_s: float = 0.1) -> RunLog:
    """‖e_p‖ = baseline before t = 2 s, then 5 mm · exp(−(t − 2)/tau_s)."""
    t = time_grid(duration_s)
    error = np.where(t < 2.0, baseline_m, 5e-3 * np.exp(-(t - 2.0) / tau_s))
    return make_log(t, error, disturbances=[DisturbanceWindow("push", 2.0, 2.05)])


# ----------------------------------------------------------------------------- RunLog
def test_position_and_orientation_error_accessors():
    t = time_grid(1.0)
    angle = np.linspace(0.0, 3.0, t.size)
    log = make_log(t, 1e-3 * np.ones_like(t), rotation_angle_rad=angle)
    np.testing.assert_allclose(log.position_error_norm(), 1e-3, rtol=1e-12)
    np.testing.assert_allclose(log.orientation_error_angle(), angle, atol=1e-9)
    assert (log.n, log.m, log.r) == (7, 6, 1)


@settings(max_examples=50, deadline=None)
@given(
    angle=st.floats(0.0, math.pi),
    axis=st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda a: np.linalg.norm(a) > 1e-3),
)
def test_orientation_angle_inverts_e_o(angle, axis):
    axis = np.asarray(axis) / np.linalg.norm(axis)
    t = np.array([0.0, DT])
    log = make_log(t, np.zeros(2), rotation_angle_rad=np.full(2, angle))
    # make_log uses a fixed axis; overwrite with the drawn one to exercise the norm.
    log.e_t[:, 3:6] = 2.0 * math.sin(angle / 2.0) * axis
    np.testing.assert_allclose(log.orientation_error_angle(), angle, atol=1e-7)


def test_position_only_task_has_no_orientation_error_but_a_drift():
    """m = 3 tracks no orientation: there is no orientation error to report (it used to be
    reported as 0 while the hand turned), and the drift is the angle turned from the start."""
    t = time_grid(1.0)
    turned = 0.53 * np.sin(np.pi * t) ** 2
    log = make_log(t, np.ones_like(t) * 1e-3, m=3, quat_WE=turning_quaternions(turned))
    assert (log.m, log.r) == (3, 4)
    assert log.orientation_error_angle() is None
    np.testing.assert_allclose(log.orientation_drift_angle(), turned, atol=1e-12)
    assert make_log(t, np.ones_like(t), m=3).orientation_drift_angle() is None


def test_npz_round_trip_is_exact(tmp_path):
    t = time_grid(3.0)
    rng = np.random.default_rng(1)
    log = make_log(
        t,
        rng.uniform(0, 1e-2, t.size),
        rotation_angle_rad=rng.uniform(0, 0.1, t.size),
        nu=rng.normal(size=(t.size, 1)),
        disturbances=[DisturbanceWindow("push link 4", 1.0, 1.2), DisturbanceWindow("tap", 2.0, 2.0)],
        wall_time_s=1.234567890123,
        name="figure_eight/ payload é",
        quat_WE=turning_quaternions(rng.uniform(0, 3.0, t.size)),
        velocity_limits=rng.uniform(1.0, 2.0, 7),
    )
    log.tau_ext[100:200, 3] = 4.5
    path = log.save_npz(tmp_path / "run.npz")
    assert path == tmp_path / "run.npz" and path.exists()
    loaded = RunLog.load_npz(path)
    assert loaded.scenario_name == log.scenario_name
    assert loaded.disturbances == log.disturbances
    assert loaded.wall_time_s == log.wall_time_s
    for name in ("t", "q", "v", "tau", "gamma", "e_t", "e_v", "nu", "p_WE", "p_WE_desired", "q_desired", "tau_ext",
                 "quat_WE", "velocity_limits", "tau_applied", "effort_limits", "position_limits"):
        a, b = getattr(log, name), getattr(loaded, name)
        assert a.dtype == b.dtype == np.float64, name
        np.testing.assert_array_equal(a, b, err_msg=name)
    # No pickle inside: numpy can read it back with pickles refused.
    with np.load(path, allow_pickle=False) as data:
        assert all(data[k].dtype != object for k in data.files)


def test_logs_of_the_previous_format_still_load(tmp_path):
    """Format 2 had no quat_WE and no velocity_limits: they load as unknown and unlimited."""
    t = time_grid(0.5)
    path = make_log(t, np.zeros_like(t), m=3).save_npz(tmp_path / "new.npz")
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files if k != "velocity_limits"}
    arrays["format_version"] = np.array(2)
    with open(tmp_path / "old.npz", "wb") as stream:
        np.savez_compressed(stream, **arrays)
    old = RunLog.load_npz(tmp_path / "old.npz")
    assert old.quat_WE is None and np.all(np.isinf(old.velocity_limits))
    np.testing.assert_array_equal(old.q, RunLog.load_npz(path).q)
    arrays["format_version"] = np.array(1)
    with open(tmp_path / "older.npz", "wb") as stream:
        np.savez_compressed(stream, **arrays)
    with pytest.raises(ValueError, match="format_version 1"):
        RunLog.load_npz(tmp_path / "older.npz")


def test_npz_round_trip_without_disturbances(tmp_path):
    t = time_grid(0.5)
    log = make_log(t, np.zeros_like(t), m=3)
    loaded = RunLog.load_npz(log.save_npz(tmp_path / "a" / "empty.npz"))
    assert loaded.disturbances == []
    np.testing.assert_array_equal(loaded.tau_ext, np.zeros((t.size, 7)))


def test_validate_names_the_wrong_field():
    t = time_grid(0.5)
    log = make_log(t, np.zeros_like(t))
    log.validate()
    log.v = log.v[:, :6]
    with pytest.raises(ValueError, match=r"RunLog\.v has shape \(501, 6\), expected \(N, n\) = \(501, 7\)"):
        log.validate()
    good = make_log(t, np.zeros_like(t))
    good.nu = np.zeros((t.size, 2))
    with pytest.raises(ValueError, match=r"RunLog\.nu .*\(501, 1\)"):
        good.validate()
    good = make_log(t, np.zeros_like(t))
    good.q_desired = np.zeros(6)
    with pytest.raises(ValueError, match=r"RunLog\.q_desired"):
        good.validate()
    with pytest.raises(ValueError, match=r"RunLog\.e_t"):
        make_log(t, np.zeros_like(t), m=5)
    with pytest.raises(ValueError, match=r"RunLog\.t must be strictly increasing"):
        make_log(t[::-1].copy(), np.zeros_like(t))


# ----------------------------------------------------------------------------- metrics
def test_settling_time_matches_analytic_crossing():
    # Baseline 0.1 mm → 2 × P95 = 0.2 mm < 0.5 mm floor → band 0.5 mm → 5 e^{−s/0.1} = 0.5 at s = 0.1 ln 10.
    metrics = compute_metrics(decaying_pulse_log(1e-4))
    (detail,) = metrics["disturbances"]
    assert detail["band_m"] == pytest.approx(0.5e-3)
    assert detail["baseline_samples"] == 1000
    assert metrics["settling_time_s"] == pytest.approx(0.1 * math.log(10.0), abs=DT)
    assert detail["settling_time_s"] == metrics["settling_time_s"]
    assert metrics["max_ee_deviation_during_disturbance_m"] == pytest.approx(5e-3)


def test_settling_band_scales_with_baseline_above_floor():
    # Baseline 0.4 mm → band 0.8 mm (above the floor) → crossing at 0.1 ln(5/0.8).
    metrics = compute_metrics(decaying_pulse_log(4e-4))
    assert metrics["disturbances"][0]["band_m"] == pytest.approx(0.8e-3)
    assert metrics["settling_time_s"] == pytest.approx(0.1 * math.log(5.0 / 0.8), abs=DT)


def test_settling_time_uses_the_last_exit_from_the_band():
    # Leaves the band, comes back inside, then leaves again for good until t = 2.5 s.
    t = time_grid(4.0)
    error = np.full_like(t, 1e-4)
    error[(t >= 2.0) & (t < 2.1)] = 3e-3
    error[(t >= 2.3) & (t < 2.5)] = 2e-3
    log = make_log(t, error, disturbances=[DisturbanceWindow("double", 2.0, 2.01)])
    assert compute_metrics(log)["settling_time_s"] == pytest.approx(0.5, abs=DT)


def test_never_settling_gives_none():
    t = time_grid(4.0)
    error = np.where(t < 2.0, 1e-4, 5e-3)
    log = make_log(t, error, disturbances=[DisturbanceWindow("stuck", 2.0, 2.1)])
    metrics = compute_metrics(log)
    assert metrics["disturbances"][0]["settling_time_s"] is None
    assert metrics["settling_time_s"] is None


def test_no_excursion_gives_zero_and_no_disturbance_gives_none():
    t = time_grid(4.0)
    error = np.full_like(t, 1e-4)
    quiet = compute_metrics(make_log(t, error, disturbances=[DisturbanceWindow("soft", 2.0, 2.1)]))
    assert quiet["settling_time_s"] == 0.0
    none = compute_metrics(make_log(t, error))
    assert none["settling_time_s"] is None
    assert none["max_ee_deviation_during_disturbance_m"] is None
    assert none["max_nullspace_deflection_rad"] is None
    assert none["disturbances"] == []


def test_look_window_stops_at_next_disturbance():
    # The first disturbance has not settled when the second starts: it did not settle.
    t = time_grid(5.0)
    error = np.full_like(t, 1e-4)
    error[(t >= 2.0) & (t < 3.0)] = 4e-3  # still outside the band when disturbance 2 starts
    error[(t >= 3.0) & (t < 3.2)] = 2e-3
    log = make_log(
        t, error, disturbances=[DisturbanceWindow("second", 3.0, 3.05), DisturbanceWindow("first", 2.0, 2.05)]
    )
    metrics = compute_metrics(log)
    first, second = metrics["disturbances"]  # sorted by start time
    assert (first["name"], second["name"]) == ("first", "second")
    assert first["look_window_end_s"] == 3.0
    assert first["settling_time_s"] is None
    assert first["max_ee_deviation_m"] == pytest.approx(4e-3)
    assert second["max_ee_deviation_m"] == pytest.approx(2e-3)
    # The second's baseline (2 s .. 3 s) is the 4 mm plateau: band = 8 mm, so it never leaves it.
    assert second["band_m"] == pytest.approx(8e-3)
    assert second["settling_time_s"] == 0.0
    assert metrics["settling_time_s"] is None
    assert metrics["max_ee_deviation_during_disturbance_m"] == pytest.approx(4e-3)


def test_short_history_uses_what_there_is():
    t = time_grid(2.0)
    error = np.where(t < 0.3, 1e-3, 1e-3 * np.exp(-(t - 0.3) / 0.1))
    error[(t >= 0.3) & (t < 0.4)] = 6e-3
    log = make_log(t, error, disturbances=[DisturbanceWindow("early", 0.3, 0.35)])
    (detail,) = compute_metrics(log, metrics_start_s=0.0)["disturbances"]
    assert detail["baseline_samples"] == 300
    assert detail["band_m"] == pytest.approx(2e-3)  # 2 × 1 mm from the 0.3 s of history
    assert detail["settling_time_s"] == pytest.approx(0.1, abs=DT)
    # At t = 0 there is no history at all: the floor band.
    at_zero = make_log(t, error, disturbances=[DisturbanceWindow("at_start", 0.0, 0.01)])
    (detail,) = compute_metrics(at_zero, metrics_start_s=0.0)["disturbances"]
    assert detail["baseline_samples"] == 0 and detail["band_m"] == pytest.approx(0.5e-3)


def test_rms_and_peak_on_a_known_signal():
    # After t = 1 s: ‖e_p‖ = A |sin(2π f t)| over whole periods → RMS A/√2, peak A.
    t = time_grid(3.0)
    amplitude = 2e-3
    error = np.where(t < 1.0, 1.0, amplitude * np.abs(np.sin(2 * np.pi * 5.0 * t)))  # huge transient before 1 s
    angle = np.where(t < 1.0, 2.0, 0.01)
    log = make_log(t, error, rotation_angle_rad=angle)
    metrics = compute_metrics(log, metrics_start_s=1.0)
    assert metrics["rms_position_error_m"] == pytest.approx(amplitude / math.sqrt(2.0), rel=1e-3)
    assert metrics["peak_position_error_m"] == pytest.approx(amplitude, rel=1e-6)
    assert metrics["rms_orientation_error_rad"] == pytest.approx(0.01, rel=1e-9)
    # With the window from t = 0 the transient dominates.
    assert compute_metrics(log, metrics_start_s=0.0)["peak_position_error_m"] == pytest.approx(1.0)


def test_position_only_task_reports_no_orientation_error_and_the_drift(tmp_path):
    t = time_grid(2.0)
    turned = np.where(t < 1.5, 0.4 * t, 0.6 - 0.2 * (t - 1.5))  # up to 0.6 rad at 1.5 s
    metrics = compute_metrics(make_log(t, np.full_like(t, 1e-3), m=3,
                                       quat_WE=turning_quaternions(turned)))
    assert metrics["rms_orientation_error_rad"] is None
    assert metrics["orientation_drift_rad"] == pytest.approx(0.6, abs=1e-9)
    written = json.loads(write_metrics_json(metrics, tmp_path / "m.json").read_text())
    assert written["rms_orientation_error_rad"] is None and written["orientation_drift_rad"] > 0.59
    # Without the orientation in the log (format 2) the drift is unknown, never 0.
    old = compute_metrics(make_log(t, np.full_like(t, 1e-3), m=3))
    assert old["rms_orientation_error_rad"] is None and old["orientation_drift_rad"] is None
    # A full-pose task reports its error; its drift from the start is not a metric.
    pose = compute_metrics(make_log(t, np.full_like(t, 1e-3), rotation_angle_rad=np.full_like(t, 0.01),
                                    quat_WE=turning_quaternions(turned)))
    assert pose["rms_orientation_error_rad"] == pytest.approx(0.01) and pose["orientation_drift_rad"] is None


def test_max_joint_speed_fraction():
    t = time_grid(1.0)
    log = make_log(t, np.zeros_like(t), velocity_limits=np.full(7, 2.0))
    assert compute_metrics(log)["max_joint_speed_fraction"] == pytest.approx(np.abs(log.v).max() / 2.0)
    assert compute_metrics(make_log(t, np.zeros_like(t)))["max_joint_speed_fraction"] is None


def test_nullspace_deflection_of_constant_nu():
    # Position-only task: r = 4. Constant ν = c from t = 0; the deflection is read from the
    # start (2 s) until 1 s after the end (3.1 s): max ‖∫ν‖ = ‖c‖ · 1.1.
    t = time_grid(4.0)
    c = np.array([0.3, -0.1, 0.2, 0.05])
    log = make_log(
        t, np.full_like(t, 1e-4), m=3, nu=np.tile(c, (t.size, 1)), disturbances=[DisturbanceWindow("d", 2.0, 2.1)]
    )
    metrics = compute_metrics(log)
    assert metrics["max_nullspace_deflection_rad"] == pytest.approx(np.linalg.norm(c) * 1.1, rel=1e-9)
    assert metrics["rms_nu"] == pytest.approx(np.linalg.norm(c), rel=1e-12)
    np.testing.assert_allclose(nullspace_displacement(t, log.nu)[-1], c * 4.0, rtol=1e-9)


def test_nullspace_deflection_takes_max_not_final_value():
    # ν = sin pulse that returns the null space to where it was: max ‖∫ν‖ = 2 a / ω at mid-period.
    t = time_grid(4.0)
    omega, a = 2 * np.pi, 0.5
    nu = np.where((t >= 2.0) & (t <= 3.0), a * np.sin(omega * (t - 2.0)), 0.0)[:, None]
    log = make_log(t, np.full_like(t, 1e-4), nu=nu, disturbances=[DisturbanceWindow("d", 2.0, 3.0)])
    assert compute_metrics(log)["max_nullspace_deflection_rad"] == pytest.approx(2 * a / omega, rel=1e-5)


def test_realtime_factor_torque_smoothness_and_max_torque():
    t = time_grid(4.0)
    step = np.array([1.0, -2.0, 0.0, 2.0, 0.0, 0.0, 0.0])  # ‖step‖ = 3
    tau = np.outer(np.arange(t.size), step) * 1e-3
    tau[:, 5] = -9.5  # constant, and the largest |τ| (the ramps reach 8 N m)
    log = make_log(t, np.full_like(t, 1e-4), tau=tau, wall_time_s=2.0)
    metrics = compute_metrics(log)
    assert metrics["realtime_factor"] == pytest.approx(2.0)
    assert metrics["torque_smoothness_Nm"] == pytest.approx(3e-3, rel=1e-9)
    assert metrics["max_joint_torque_Nm"] == pytest.approx(9.5)
    assert compute_metrics(make_log(t, np.zeros_like(t), wall_time_s=0.0))["realtime_factor"] is None


@pytest.mark.parametrize("start", [-0.1, 4.5, float("nan")])
def test_metrics_start_outside_log_is_rejected(start):
    log = decaying_pulse_log(1e-4)
    with pytest.raises(ValueError, match="metrics_start_s"):
        compute_metrics(log, metrics_start_s=start)


def test_every_metric_has_a_definition():
    metrics = compute_metrics(decaying_pulse_log(1e-4))
    definitions = metric_definitions()
    assert set(definitions) == set(metrics)
    assert all(len(text) > 20 for text in definitions.values())


def test_write_metrics_json(tmp_path):
    metrics = compute_metrics(decaying_pulse_log(1e-4))
    metrics["numpy_value"] = np.float32(0.5)
    path = write_metrics_json(metrics, tmp_path / "out" / "metrics.json")
    text = path.read_text()
    loaded = json.loads(text)
    assert loaded["settling_time_s"] == pytest.approx(0.1 * math.log(10.0), abs=DT)
    assert loaded["numpy_value"] == 0.5
    assert loaded["disturbances"][0]["name"] == "push"
    assert "\n  " in text  # indented
    never = compute_metrics(make_log(time_grid(2.0), np.full(2001, 1e-4)))
    assert '"settling_time_s": null' in write_metrics_json(never, tmp_path / "n.json").read_text()


def test_write_metrics_json_refuses_nan(tmp_path):
    metrics = compute_metrics(decaying_pulse_log(1e-4))
    metrics["disturbances"][0]["band_m"] = float("nan")
    with pytest.raises(ValueError, match=r"disturbances\[0\]\.band_m"):
        write_metrics_json(metrics, tmp_path / "bad.json")
    assert not (tmp_path / "bad.json").exists()
    with pytest.raises(ValueError, match="rms_nu"):
        write_metrics_json({"rms_nu": np.float64(np.inf)}, tmp_path / "bad.json")


# ----------------------------------------------------------------------------- plots
@pytest.mark.parametrize("m", [6, 3])
def test_plot_run_writes_non_blank_pngs(tmp_path, m):
    t = time_grid(4.0)
    error = np.where(t < 2.0, 1e-4 * (1 + 0.3 * np.sin(40 * t)), 5e-3 * np.exp(-(t - 2.0) / 0.1) + 1e-4)
    r = 7 - m
    nu = np.where(t[:, None] >= 2.0, 0.2 * np.exp(-(t[:, None] - 2.0) / 0.2), 0.0) * np.linspace(1, -1, r)
    log = make_log(
        t,
        error,
        m=m,
        rotation_angle_rad=1e-3 * (1.5 + np.sin(2 * t)),
        nu=nu,
        disturbances=[DisturbanceWindow("push_link4", 2.0, 2.1)],
        name=f"synthetic_m{m}",
    )
    paths = plot_run(log, tmp_path / "plots")
    assert [p.name for p in paths] == list(PLOT_FILE_NAMES)
    for path in paths:
        assert path.exists() and path.stat().st_size > 20_000, path
        image = imread(path)
        assert image.shape[0] > 400 and image.shape[1] > 800, path
        assert float(np.var(image[..., :3])) > 1e-3, f"{path} looks blank"


def test_orientation_plot_of_a_position_only_task_shows_the_drift():
    """No zero 'orientation error' line for m = 3: the panel draws the angle turned."""
    from matplotlib.figure import Figure

    from nsimp_drake.viz.plotting import _draw_orientation_error

    t = time_grid(2.0)
    turned = 0.3 * np.sin(np.pi * t / 2.0)
    ax = Figure().add_subplot()
    _draw_orientation_error(ax, make_log(t, np.full_like(t, 1e-3), m=3, quat_WE=turning_quaternions(turned)))
    np.testing.assert_allclose(ax.lines[0].get_ydata(), 1e3 * turned, atol=1e-9)
    assert "drift" in ax.get_title() and "drift" in ax.get_ylabel()
    ax = Figure().add_subplot()
    _draw_orientation_error(ax, make_log(t, np.full_like(t, 1e-3), rotation_angle_rad=np.full_like(t, 0.01)))
    np.testing.assert_allclose(ax.lines[0].get_ydata(), 10.0, rtol=1e-9)
    assert "error" in ax.get_title()
