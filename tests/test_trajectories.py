"""Tests for nsimp_drake.tasks.trajectories and nsimp_drake.tasks.pose_trajectory_source."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from nsimp_drake.tasks.pose_trajectory_source import PoseTrajectorySource
from nsimp_drake.tasks.trajectories import (
    PoseSample,
    Waypoint,
    WaypointPoseTrajectory,
    WaypointTrajectoryConfig,
    quintic_time_scaling,
    sample_path,
)

# A typical iiwa end-effector start pose: in front of the robot, tool pointing down.
X_WE_START = RigidTransform(RollPitchYaw(np.pi, 0.0, np.pi / 2), [0.55, 0.0, 0.45])

# Max |d^3 s / d tau^3| of the quintic scaling (reached at tau = 0 and tau = 1).
QUINTIC_PEAK_JERK = 60.0

HYPOTHESIS = settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)


@pytest.fixture(scope="module")
def default_traj() -> WaypointPoseTrajectory:
    return WaypointPoseTrajectory(WaypointTrajectoryConfig(), X_WE_START)


# ----- helpers -------------------------------------------------------------------


def rotation_log_W(R_a: RotationMatrix, R_b: RotationMatrix) -> np.ndarray:
    """Rotation vector (axis * angle) [rad] of R_a R_b^T, a rotation in the world frame."""
    aa = (R_a @ R_b.inverse()).ToAngleAxis()
    return aa.angle() * np.asarray(aa.axis())


def rotation_distance(R_a: RotationMatrix, R_b: RotationMatrix) -> float:
    """Angle [rad] of R_a R_b^T."""
    return float((R_a @ R_b.inverse()).ToAngleAxis().angle())


def segment_lengths_and_angles(traj: WaypointPoseTrajectory):
    poses = traj.waypoint_poses()
    n = len(poses)
    L = [
        np.linalg.norm(poses[(i + 1) % n].translation() - poses[i].translation())
        for i in range(n)
    ]
    theta = [rotation_distance(poses[(i + 1) % n].rotation(), poses[i].rotation()) for i in range(n)]
    return max(L), max(theta)


def jerk_bound(traj: WaypointPoseTrajectory) -> float:
    """Upper bound on any one component of d/dt A_WE [rad/s^3 or m/s^3]."""
    L, theta = segment_lengths_and_angles(traj)
    return QUINTIC_PEAK_JERK * max(L, theta) / traj.segment_duration() ** 3


def jerk_norm_bound(traj: WaypointPoseTrajectory) -> float:
    """Upper bound on the norm of the 6-vector d/dt A_WE (mixed units, as in A_WE)."""
    L, theta = segment_lengths_and_angles(traj)
    return QUINTIC_PEAK_JERK * math.hypot(L, theta) / traj.segment_duration() ** 3


def central_difference_V(traj, t, h):
    """[w; v] from central differences of R and p [rad/s; m/s]."""
    a = traj.sample(t + h)
    b = traj.sample(t - h)
    w = rotation_log_W(a.R_WE, b.R_WE) / (2 * h)
    v = (a.p_WE - b.p_WE) / (2 * h)
    return np.concatenate([w, v])


def central_difference_A(traj, t, h):
    """[alpha; a] from central differences of the analytic V_WE [rad/s^2; m/s^2]."""
    return (traj.sample(t + h).V_WE - traj.sample(t - h).V_WE) / (2 * h)


def sample_times_for(traj: WaypointPoseTrajectory, rng: np.random.Generator) -> np.ndarray:
    """Random times, plus times close to every corner and to both ends of the holds."""
    T = traj.segment_duration()
    corners = traj.corner_times()
    near = np.concatenate(
        [corners + d for d in (-0.1 * T, -1e-3, -1e-5, 1e-5, 1e-3, 0.1 * T)]
        + [corners[:-1] + 0.5 * T]
    )
    rand = rng.uniform(0.0, traj.duration() + 0.5, size=200)
    return np.concatenate([near, rand])


def expected_waypoint_pose(config: WaypointTrajectoryConfig, X_start: RigidTransform, k: int):
    """Pose of waypoint k (0 = start), built from the config in the test's own way."""
    if k == 0:
        return X_start.translation(), X_start.rotation()
    wp = config.waypoints[k - 1]
    p = X_start.translation() + np.array(wp.position_offset_W)
    R = RotationMatrix(RollPitchYaw(wp.rpy_offset_W)) @ X_start.rotation()
    return p, R


def check_exact_derivatives(traj, times, h_V=1e-6, h_A=1e-7):
    # A central difference across a corner, where the jerk jumps, is off by
    # at most (h / 2) * max|jerk|. Add this bound to the base tolerance of 1e-6.
    # For the default config it is about 5e-7.
    tol_V = 1e-6
    tol_A = 1e-6 + 0.5 * h_A * jerk_bound(traj)
    for t in times:
        s = traj.sample(t)
        np.testing.assert_allclose(
            s.V_WE, central_difference_V(traj, t, h_V), rtol=0, atol=tol_V, err_msg=f"V_WE at t={t}"
        )
        np.testing.assert_allclose(
            s.A_WE, central_difference_A(traj, t, h_A), rtol=0, atol=tol_A, err_msg=f"A_WE at t={t}"
        )


# ----- strategies ----------------------------------------------------------------

offsets = st.lists(st.floats(-0.3, 0.3), min_size=3, max_size=3)
rpys = st.lists(st.floats(-0.6, 0.6), min_size=3, max_size=3)
waypoint_st = st.builds(Waypoint, position_offset_W=offsets, rpy_offset_W=rpys)
config_st = st.builds(
    WaypointTrajectoryConfig,
    waypoints=st.lists(waypoint_st, min_size=1, max_size=5),
    segment_duration_s=st.floats(0.5, 3.0),
    start_hold_s=st.floats(0.0, 1.0),
    laps=st.integers(1, 3),
)
start_pose_st = st.builds(
    lambda rpy, p: RigidTransform(RollPitchYaw(rpy), p),
    st.lists(st.floats(-math.pi, math.pi), min_size=3, max_size=3),
    st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
)


# ----- time scaling ---------------------------------------------------------------


def test_quintic_time_scaling_boundary_values_and_derivatives():
    assert quintic_time_scaling(0.0) == (0.0, 0.0, 0.0)
    s1, ds1, dds1 = quintic_time_scaling(1.0)
    assert s1 == pytest.approx(1.0, abs=1e-15)
    assert ds1 == pytest.approx(0.0, abs=1e-15)
    assert dds1 == pytest.approx(0.0, abs=1e-13)
    assert quintic_time_scaling(0.5)[1] == pytest.approx(1.875)
    h = 1e-6
    for tau in np.linspace(0.01, 0.99, 41):
        s, ds, dds = quintic_time_scaling(tau)
        sp, dsp, _ = quintic_time_scaling(tau + h)
        sm, dsm, _ = quintic_time_scaling(tau - h)
        assert ds == pytest.approx((sp - sm) / (2 * h), abs=1e-8)
        assert dds == pytest.approx((dsp - dsm) / (2 * h), abs=1e-7)
    # Clamped outside [0, 1].
    assert quintic_time_scaling(-0.3) == (0.0, 0.0, 0.0)
    assert quintic_time_scaling(1.7)[0] == pytest.approx(1.0)


# ----- exact velocity and acceleration --------------------------------------------------


def test_default_velocity_and_acceleration_match_finite_differences(default_traj):
    times = sample_times_for(default_traj, np.random.default_rng(0))
    check_exact_derivatives(default_traj, times)


@HYPOTHESIS
@given(config=config_st, X_start=start_pose_st, seed=st.integers(0, 2**32 - 1))
def test_random_velocity_and_acceleration_match_finite_differences(config, X_start, seed):
    traj = WaypointPoseTrajectory(config, X_start)
    rng = np.random.default_rng(seed)
    times = sample_times_for(traj, rng)
    check_exact_derivatives(traj, rng.choice(times, size=60, replace=False))


@HYPOTHESIS
@given(t=st.floats(0.0, 18.0))
def test_default_derivatives_at_any_time(default_traj, t):
    check_exact_derivatives(default_traj, [t])


def test_acceleration_matches_second_difference_of_position(default_traj):
    # An independent check of a = p_ddot, which does not use the analytic V.
    h = 1e-4
    for t in np.linspace(0.0, default_traj.duration(), 157):
        p = [default_traj.sample(t + k * h).p_WE for k in (-1, 0, 1)]
        a_fd = (p[2] - 2 * p[1] + p[0]) / h**2
        # Error: truncation up to (h / 3) * jerk across a corner, plus rounding (~1e-8).
        np.testing.assert_allclose(
            default_traj.sample(t).A_WE[3:], a_fd, atol=1e-4 * jerk_bound(default_traj) + 1e-6
        )


def test_zero_rotation_segments_have_zero_angular_velocity():
    config = WaypointTrajectoryConfig(
        waypoints=[Waypoint([0.2, 0.0, 0.0], [0.0, 0.0, 0.0]), Waypoint([0.2, 0.2, 0.0], [0.0, 0.0, 0.0])],
        laps=1,
    )
    traj = WaypointPoseTrajectory(config, X_WE_START)
    for t in np.linspace(0.0, traj.duration(), 101):
        s = traj.sample(t)
        np.testing.assert_array_equal(s.V_WE[:3], np.zeros(3))
        np.testing.assert_array_equal(s.A_WE[:3], np.zeros(3))
        assert rotation_distance(s.R_WE, X_WE_START.rotation()) < 1e-12
    check_exact_derivatives(traj, sample_times_for(traj, np.random.default_rng(1)))


# ----- continuity ----------------------------------------------------------------


@pytest.mark.parametrize("delta", [1e-9, 1e-11])
def test_continuity_across_corners_and_holds(default_traj, delta):
    traj = default_traj
    for t in traj.corner_times():
        a = traj.sample(t - delta)
        b = traj.sample(t + delta)
        c = traj.sample(t)
        for x in (a, c):
            assert np.linalg.norm(x.p_WE - b.p_WE) < 1e-8, t
            assert rotation_distance(x.R_WE, b.R_WE) < 1e-8, t
            assert np.linalg.norm(x.V_WE - b.V_WE) < 1e-7, t
            assert np.linalg.norm(x.A_WE - b.A_WE) < 1e-7, t
        # At rest on the corner.
        assert np.linalg.norm(c.V_WE) < 1e-12
        assert np.linalg.norm(c.A_WE) < 1e-10


def test_dense_sampling_has_no_jumps(default_traj):
    """Lipschitz bounds between neighbouring samples, using the analytic peak values.

    A jump anywhere (in p, R, V or A) would break one of these bounds.
    """
    traj = default_traj
    dt = 5e-4
    times = np.arange(-0.1, traj.duration() + 0.1, dt)
    samples = [traj.sample(t) for t in times]
    v_max = traj.peak_linear_speed()
    w_max = traj.peak_angular_speed()
    a_max = traj.peak_linear_acceleration()
    alpha_max = traj.peak_angular_acceleration()
    j_max = jerk_norm_bound(traj)
    slack = 1.0 + 1e-6
    for s0, s1 in zip(samples[:-1], samples[1:]):
        assert np.linalg.norm(s1.p_WE - s0.p_WE) <= v_max * dt * slack + 1e-12
        assert rotation_distance(s1.R_WE, s0.R_WE) <= w_max * dt * slack + 1e-12
        assert np.linalg.norm(s1.V_WE[3:] - s0.V_WE[3:]) <= a_max * dt * slack + 1e-12
        assert np.linalg.norm(s1.V_WE[:3] - s0.V_WE[:3]) <= alpha_max * dt * slack + 1e-12
        assert np.linalg.norm(s1.A_WE - s0.A_WE) <= j_max * dt * slack + 1e-12


def test_holds_before_start_and_after_end(default_traj):
    traj = default_traj
    for t in [-5.0, 0.0, 0.25, traj.start_time(), traj.end_time(), traj.end_time() + 3.0, 1e6]:
        s = traj.sample(t)
        np.testing.assert_allclose(s.p_WE, X_WE_START.translation(), atol=1e-12)
        assert rotation_distance(s.R_WE, X_WE_START.rotation()) < 1e-12
        np.testing.assert_allclose(s.V_WE, np.zeros(6), atol=1e-12)
        np.testing.assert_allclose(s.A_WE, np.zeros(6), atol=1e-10)
    # It really moves in between.
    t_mid = traj.start_time() + 0.5 * traj.segment_duration()
    assert np.linalg.norm(traj.sample(t_mid).V_WE[3:]) > 0.1
    with pytest.raises(ValueError, match="finite"):
        traj.sample(float("nan"))


# ----- waypoints and laps --------------------------------------------------------------


@HYPOTHESIS
@given(config=config_st, X_start=start_pose_st)
def test_passes_through_every_waypoint_and_returns_to_start(config, X_start):
    traj = WaypointPoseTrajectory(config, X_start)
    n = len(config.waypoints) + 1
    corners = traj.corner_times()
    assert len(corners) == config.laps * n + 1
    np.testing.assert_allclose(np.diff(corners), config.segment_duration_s, rtol=1e-12)
    assert corners[0] == pytest.approx(config.start_hold_s)
    assert corners[-1] == pytest.approx(traj.end_time())
    for j, t in enumerate(corners):
        p_exp, R_exp = expected_waypoint_pose(config, X_start, j % n)
        for tt in (t, t - 1e-12, t + 1e-12):
            s = traj.sample(tt)
            np.testing.assert_allclose(s.p_WE, p_exp, atol=1e-10)
            assert rotation_distance(s.R_WE, R_exp) < 1e-10
            assert np.linalg.norm(s.V_WE) < 1e-9
    assert len(traj.lap_end_times()) == config.laps
    for t in traj.lap_end_times():
        s = traj.sample(t)
        np.testing.assert_allclose(s.p_WE, X_start.translation(), atol=1e-10)
        assert rotation_distance(s.R_WE, X_start.rotation()) < 1e-10


@HYPOTHESIS
@given(config=config_st, X_start=start_pose_st)
def test_segments_are_straight_lines_with_single_axis_rotation(config, X_start):
    traj = WaypointPoseTrajectory(config, X_start)
    T = config.segment_duration_s
    for t0 in traj.corner_times()[:-1]:
        p0 = traj.sample(t0).p_WE
        p1 = traj.sample(t0 + T).p_WE
        R0 = traj.sample(t0).R_WE
        R1 = traj.sample(t0 + T).R_WE
        theta = rotation_distance(R1, R0)
        for tau in (0.2, 0.5, 0.9):
            s = traj.sample(t0 + tau * T)
            sigma = quintic_time_scaling(tau)[0]
            np.testing.assert_allclose(s.p_WE, p0 + sigma * (p1 - p0), atol=1e-12)
            # Rotation about a fixed axis: angles add up along the segment.
            assert rotation_distance(s.R_WE, R0) == pytest.approx(sigma * theta, abs=1e-9)
            assert rotation_distance(R1, s.R_WE) == pytest.approx((1 - sigma) * theta, abs=1e-9)


# ----- default config: duration, speed, sharp corners ---------------------------------


def test_default_config_duration_and_peak_speed(default_traj):
    traj = default_traj
    assert traj.duration() >= 10.0
    assert traj.end_time() - traj.start_time() >= 10.0  # moving for at least 10 s
    assert traj.peak_linear_speed() >= 0.3
    # Dense sampling agrees with the analytic peak. The quintic peaks at mid-segment.
    times = np.concatenate(
        [np.linspace(0.0, traj.duration(), 20001), traj.corner_times()[:-1] + 0.5 * traj.segment_duration()]
    )
    speeds = np.array([np.linalg.norm(traj.sample(t).V_WE[3:]) for t in times])
    assert speeds.max() >= 0.3
    assert speeds.max() == pytest.approx(traj.peak_linear_speed(), rel=1e-9)
    # The path also agrees with the speed: path length / time is below the peak.
    path = sample_path(traj, np.linspace(traj.start_time(), traj.end_time(), 20001))
    dt = (traj.end_time() - traj.start_time()) / 20000
    assert np.max(np.linalg.norm(np.diff(path, axis=0), axis=1)) / dt <= traj.peak_linear_speed() * (1 + 1e-6)


def test_default_config_has_sharp_corners_in_3d(default_traj):
    traj = default_traj
    T = traj.segment_duration()
    # Direction of travel at mid-segment, just before and just after each corner.
    turns = []
    for t in traj.corner_times()[1:-1]:
        v_in = traj.sample(t - 0.5 * T).V_WE[3:]
        v_out = traj.sample(t + 0.5 * T).V_WE[3:]
        c = v_in @ v_out / (np.linalg.norm(v_in) * np.linalg.norm(v_out))
        turns.append(math.degrees(math.acos(np.clip(c, -1.0, 1.0))))
    assert max(turns) >= 90.0
    assert sum(turn >= 89.999 for turn in turns) >= 3
    # The motion spans all three world axes.
    path = sample_path(traj, np.linspace(0.0, traj.duration(), 2001))
    extent = path.max(axis=0) - path.min(axis=0)
    assert np.all(extent >= 0.1), extent
    assert np.all(np.abs(path - X_WE_START.translation()) <= 0.2 + 1e-12)


def test_default_config_orientation_changes(default_traj):
    traj = default_traj
    times = np.linspace(0.0, traj.duration(), 4001)
    angles = [rotation_distance(traj.sample(t).R_WE, X_WE_START.rotation()) for t in times]
    assert max(angles) >= 0.2
    # Rotations about different world axes: the angular velocity directions
    # at mid-segment span 3-D.
    T = traj.segment_duration()
    w = np.array([traj.sample(t + 0.5 * T).V_WE[:3] for t in traj.corner_times()[:-1]])
    assert np.linalg.matrix_rank(w, tol=1e-3) == 3


def test_sample_path_shape(default_traj):
    times = np.linspace(0.0, default_traj.duration(), 17)
    path = sample_path(default_traj, times)
    assert path.shape == (17, 3)
    np.testing.assert_allclose(path[5], default_traj.sample(times[5]).p_WE)
    assert sample_path(default_traj, 1.0).shape == (1, 3)


def test_pose_sample_is_frozen(default_traj):
    s = default_traj.sample(2.0)
    assert isinstance(s, PoseSample)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.p_WE = np.zeros(3)
    X = s.X_WE()
    np.testing.assert_array_equal(X.translation(), s.p_WE)


def test_trajectory_does_not_alias_config():
    config = WaypointTrajectoryConfig()
    traj = WaypointPoseTrajectory(config, X_WE_START)
    end = traj.end_time()
    p2 = traj.sample(traj.corner_times()[2]).p_WE.copy()
    config.waypoints[1].position_offset_W[0] = 5.0
    config.laps = 7
    assert traj.end_time() == end
    np.testing.assert_array_equal(traj.sample(traj.corner_times()[2]).p_WE, p2)
    assert traj.config().laps == 2


# ----- validate -----------------------------------------------------------------


def _with_waypoint(k, **kwargs):
    config = WaypointTrajectoryConfig()
    config.waypoints[k] = dataclasses.replace(config.waypoints[k], **kwargs)
    return config


@pytest.mark.parametrize(
    "config, message",
    [
        (WaypointTrajectoryConfig(segment_duration_s=-1.0), r"trajectory\.segment_duration_s must be a number > 0 \[s\], got -1"),
        (WaypointTrajectoryConfig(segment_duration_s=0.0), r"trajectory\.segment_duration_s must be a number > 0 \[s\], got 0"),
        (WaypointTrajectoryConfig(segment_duration_s=float("nan")), r"segment_duration_s"),
        (WaypointTrajectoryConfig(segment_duration_s=float("inf")), r"segment_duration_s"),
        (WaypointTrajectoryConfig(start_hold_s=-0.1), r"trajectory\.start_hold_s must be a number >= 0 \[s\], got -0\.1"),
        (WaypointTrajectoryConfig(laps=0), r"laps must be an integer >= 1"),
        (WaypointTrajectoryConfig(laps=1.5), r"laps must be an integer >= 1"),
        (WaypointTrajectoryConfig(laps=True), r"laps"),
        (WaypointTrajectoryConfig(waypoints=[]), r"waypoints must be a non-empty list"),
        (_with_waypoint(2, position_offset_W=[0.1, 0.2]), r"waypoints\[2\]\.position_offset_W must be a list of 3 finite numbers \[m\], got \[0\.1, 0\.2\]"),
        (_with_waypoint(0, rpy_offset_W=[0.0, 0.0, 0.0, 0.0]), r"waypoints\[0\]\.rpy_offset_W must be a list of 3 finite numbers \[rad\], got \[0\.0, 0\.0, 0\.0, 0\.0\]"),
        (_with_waypoint(1, rpy_offset_W=[0.0, float("inf"), 0.0]), r"waypoints\[1\]\.rpy_offset_W\[1\] must be a finite number \[rad\], got inf"),
        (_with_waypoint(3, position_offset_W=0.5), r"waypoints\[3\]\.position_offset_W must be a list of 3"),
    ],
)
def test_validate_rejects_bad_values(config, message):
    with pytest.raises(ValueError, match=message):
        config.validate()
    with pytest.raises(ValueError, match=message):
        WaypointPoseTrajectory(config, X_WE_START)


def test_validate_accepts_defaults_and_edge_values():
    WaypointTrajectoryConfig().validate()
    WaypointTrajectoryConfig(start_hold_s=0.0, laps=1, segment_duration_s=1e-3).validate()
    WaypointTrajectoryConfig(waypoints=[Waypoint()]).validate()


# ----- YAML ----------------------------------------------------------------------


def test_yaml_load_overrides_some_fields():
    data = """
segment_duration_s: 1.5
laps: 3
"""
    config = yaml_load_typed(schema=WaypointTrajectoryConfig, data=data)
    assert config.segment_duration_s == 1.5
    assert config.laps == 3
    assert config.start_hold_s == WaypointTrajectoryConfig().start_hold_s
    assert config.waypoints == WaypointTrajectoryConfig().waypoints
    config.validate()


def test_yaml_load_waypoints():
    data = """
waypoints:
  - position_offset_W: [0.1, 0.0, 0.0]
    rpy_offset_W: [0.0, 0.0, 0.3]
  - position_offset_W: [0.1, 0.1, 0.05]
"""
    config = yaml_load_typed(schema=WaypointTrajectoryConfig, data=data)
    assert len(config.waypoints) == 2
    assert config.waypoints[0] == Waypoint([0.1, 0.0, 0.0], [0.0, 0.0, 0.3])
    assert config.waypoints[1].rpy_offset_W == [0.0, 0.0, 0.0]  # default
    traj = WaypointPoseTrajectory(config, X_WE_START)
    assert traj.num_segments_per_lap() == 3


def test_yaml_round_trip():
    config = WaypointTrajectoryConfig(segment_duration_s=0.9, laps=4, start_hold_s=0.0)
    config.waypoints[2].rpy_offset_W = [0.125, -0.25, 0.5]
    text = yaml_dump_typed(config)
    assert yaml_load_typed(schema=WaypointTrajectoryConfig, data=text) == config
    assert yaml_load_typed(
        schema=WaypointTrajectoryConfig, data=yaml_dump_typed(WaypointTrajectoryConfig())
    ) == WaypointTrajectoryConfig()


@pytest.mark.parametrize(
    "data",
    [
        "segment_duration: 1.0\n",  # misspelled key
        "waypoints:\n  - position_offset: [0.1, 0.0, 0.0]\n",  # unknown key in a waypoint
    ],
)
def test_yaml_unknown_key_is_an_error(data):
    with pytest.raises(RuntimeError, match="unknown"):
        yaml_load_typed(schema=WaypointTrajectoryConfig, data=data)


def test_yaml_wrong_type_is_an_error_and_bad_values_need_validate():
    with pytest.raises(RuntimeError):
        yaml_load_typed(schema=WaypointTrajectoryConfig, data="laps: 1.5\n")
    # yaml_load_typed does not check ranges; validate() does.
    config = yaml_load_typed(schema=WaypointTrajectoryConfig, data="segment_duration_s: -1\n")
    with pytest.raises(ValueError, match="segment_duration_s"):
        config.validate()


# ----- LeafSystem -----------------------------------------------------------------


PORTS = ["X_WE_desired", "V_WE_desired", "A_WE_desired", "p_WE_desired"]


def test_source_ports(default_traj):
    system = PoseTrajectorySource(default_traj)
    assert system.num_input_ports() == 0
    assert [system.get_output_port(i).get_name() for i in range(system.num_output_ports())] == PORTS
    assert system.GetOutputPort("V_WE_desired").size() == 6
    assert system.GetOutputPort("A_WE_desired").size() == 6
    assert system.GetOutputPort("p_WE_desired").size() == 3
    assert system.trajectory() is default_traj


def test_source_outputs_match_sample(default_traj):
    system = PoseTrajectorySource(default_traj)
    context = system.CreateDefaultContext()
    for t in [0.0, 0.7, 2.0, 5.55, default_traj.corner_times()[4], 11.0, default_traj.end_time() + 1]:
        context.SetTime(t)
        s = default_traj.sample(t)
        X = system.GetOutputPort("X_WE_desired").Eval(context)
        assert isinstance(X, RigidTransform)
        np.testing.assert_allclose(X.GetAsMatrix4(), s.X_WE().GetAsMatrix4(), atol=1e-15)
        np.testing.assert_allclose(system.GetOutputPort("V_WE_desired").Eval(context), s.V_WE, atol=1e-15)
        np.testing.assert_allclose(system.GetOutputPort("A_WE_desired").Eval(context), s.A_WE, atol=1e-15)
        np.testing.assert_allclose(system.GetOutputPort("p_WE_desired").Eval(context), s.p_WE, atol=1e-15)


def test_source_outputs_follow_time_in_a_simulation(default_traj):
    # The outputs depend on time only, so cached values must be refreshed as time advances.
    builder = DiagramBuilder()
    source = builder.AddSystem(PoseTrajectorySource(default_traj))
    logger = LogVectorOutput(source.GetOutputPort("p_WE_desired"), builder, publish_period=0.1)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(3.0)
    log = logger.FindLog(simulator.get_context())
    assert log.sample_times().size >= 30
    for t, p in zip(log.sample_times(), log.data().T):
        np.testing.assert_allclose(p, default_traj.sample(t).p_WE, atol=1e-12)


def test_source_samples_the_trajectory_once_per_time(default_traj):
    """Every port reads one cached sample: 4 ports at one time, one sample; a new time, another."""
    calls = []

    class Counting:
        def sample(self, t):
            calls.append(t)
            return default_traj.sample(t)

    system = PoseTrajectorySource(Counting())
    context = system.CreateDefaultContext()
    for t in (0.7, 2.0):
        context.SetTime(t)
        for name in PORTS:
            system.GetOutputPort(name).Eval(context)
    assert calls == [0.7, 2.0]


def test_sample_many_equals_sample_at_every_time(default_traj):
    """The vectorized sampling (used for logs) gives `sample`'s values to rounding, the holds
    exactly, including before the start, at every corner, on segment ends and after the end."""
    times = np.concatenate((np.linspace(-1.0, default_traj.end_time() + 1.0, 4001),
                            default_traj.corner_times(), default_traj.corner_times() + 1e-12,
                            [default_traj.start_time(), default_traj.end_time()]))
    batch = default_traj.sample_many(times)
    for k, t in enumerate(times):
        s = default_traj.sample(t)
        for got, want in ((batch.p_WE[k], s.p_WE), (batch.R_WE[k], s.R_WE.matrix()),
                          (batch.V_WE[k], s.V_WE), (batch.A_WE[k], s.A_WE)):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-14, err_msg=f"t = {t}")
        if t <= default_traj.start_time() or t >= default_traj.end_time():
            assert np.array_equal(batch.p_WE[k], s.p_WE) and not batch.V_WE[k].any()
    with pytest.raises(ValueError, match="finite"):
        default_traj.sample_many([0.0, np.nan])


def test_sample_poses_falls_back_to_sample_for_any_trajectory(default_traj):
    from nsimp_drake.tasks.hold_pose import ConstantPoseTrajectory, HoldPoseConfig
    from nsimp_drake.tasks.pose_sample import sample_poses

    class Plain:  # only `sample`, as the live target of `inspect` has
        def sample(self, t):
            return default_traj.sample(t)

    times = np.linspace(0.0, 3.0, 31)
    fallback, vectorized = sample_poses(Plain(), times), sample_poses(default_traj, times)
    for field in ("p_WE", "R_WE", "V_WE", "A_WE"):
        np.testing.assert_allclose(getattr(fallback, field), getattr(vectorized, field), atol=1e-14)
    hold = ConstantPoseTrajectory(HoldPoseConfig([0.1, 0.0, 0.0], [0.0, 0.2, 0.0]),
                                  default_traj.X_WE_start())
    held = sample_poses(hold, times)
    assert held.R_WE.shape == (31, 3, 3)
    np.testing.assert_array_equal(held.p_WE, np.tile(hold.sample(0.0).p_WE, (31, 1)))
