"""Pins of DESIGN.md §2.5 (orientation error sign and double cover) and §2.8 (D_ν = 5 I_r)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydrake.common.eigen_geometry import AngleAxis, Quaternion
from pydrake.math import RotationMatrix

from nsimp_drake.control.gains import NullSpaceImpedanceGains
from nsimp_drake.control.orientation import (
    error_quaternion,
    orientation_error,
    orientation_potential,
)

vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array)


def rotation(axis_angle: np.ndarray) -> RotationMatrix:
    angle = np.linalg.norm(axis_angle)
    if angle < 1e-12:
        return RotationMatrix()
    return RotationMatrix(AngleAxis(angle, axis_angle / angle))


@settings(max_examples=60, deadline=None)
@given(vectors, vectors, vectors, vectors)
def test_error_rate_matches_desired_minus_actual_angular_velocity(a, b, w_d, w_e):
    """ė_o = (η I − S(ε)) ω_d − (η I + S(ε)) ω_e → ω_d − ω_e near zero, like ṗ_ε = ṗ_d − ṗ_e."""
    R_d, R_e = rotation(2.0 * a), rotation(1.2 * b)
    h = 1e-6
    step = lambda s: orientation_error(rotation(s * h * w_d) @ R_d, rotation(s * h * w_e) @ R_e)
    rate = (step(1.0) - step(-1.0)) / (2.0 * h)
    eta, *eps = error_quaternion(R_d, R_e)
    eps = np.asarray(eps)
    S = np.array([[0, -eps[2], eps[1]], [eps[2], 0, -eps[0]], [-eps[1], eps[0], 0]])
    np.testing.assert_allclose(rate, (eta * np.eye(3) - S) @ w_d - (eta * np.eye(3) + S) @ w_e,
                               atol=1e-6)


def test_error_rate_near_zero_is_plus_the_angular_velocity_error():
    """The seed's ω_ε = ω_e − ω_d has the opposite sign: we pin ours."""
    w = np.array([0.3, -0.2, 0.5])
    h = 1e-7
    e_o = orientation_error(rotation(h * w), RotationMatrix())
    np.testing.assert_allclose(e_o / h, w, rtol=1e-6)


@settings(max_examples=60, deadline=None)
@given(vectors, vectors, vectors, vectors)
def test_potential_rate_is_error_dot_angular_velocity_error(a, b, w_d, w_e):
    """V_o = 4 k (1 − η) has V̇_o = k e_oᵀ (ω_d − ω_e), which the Lyapunov proof needs."""
    R_d, R_e = rotation(2.0 * a), rotation(1.2 * b)
    h = 1e-6
    V = lambda s: orientation_potential(rotation(s * h * w_d) @ R_d, rotation(s * h * w_e) @ R_e, 500.0)
    rate = (V(1.0) - V(-1.0)) / (2.0 * h)
    expected = 500.0 * orientation_error(R_d, R_e) @ (w_d - w_e)
    assert rate == pytest.approx(expected, abs=2e-3)


def test_double_cover_is_resolved():
    """Both quaternion signs of the same rotation give the same, short-way error."""
    R_e = RotationMatrix(Quaternion(np.array([0.1, 0.7, -0.7, 0.1]) / np.linalg.norm([0.1, 0.7, -0.7, 0.1])))
    R_d = RotationMatrix(AngleAxis(0.3, [0.0, 0.0, 1.0])) @ R_e
    assert error_quaternion(R_d, R_e)[0] > 0.0
    np.testing.assert_allclose(orientation_error(R_d, R_e), [0, 0, 2 * np.sin(0.15)], atol=1e-12)
    # Just below and above a half turn the error stays bounded by 2 and points the short way.
    for angle in (np.pi - 1e-3, np.pi + 1e-3):
        e_o = orientation_error(RotationMatrix(AngleAxis(angle, [1.0, 0.0, 0.0])), RotationMatrix())
        assert np.linalg.norm(e_o) <= 2.0
        assert np.sign(e_o[0]) == (1.0 if angle < np.pi else -1.0)


def test_seed_gain_table_reads_D_nu_as_5_I_r():
    matrices = NullSpaceImpedanceGains().matrices(n=7, m=6)
    np.testing.assert_array_equal(matrices.D_nu, 5.0 * np.eye(1))
    np.testing.assert_array_equal(matrices.D_v, np.diag([30, 30, 30, 300, 300, 300]))
    np.testing.assert_array_equal(matrices.K_v, 500.0 * np.eye(6))
    np.testing.assert_array_equal(matrices.K_I, 150.0 * np.eye(7))
    assert NullSpaceImpedanceGains().matrices(n=7, m=3).D_nu.shape == (4, 4)
    with pytest.raises(ValueError, match=r"controller\.gains\.D_nu must be a list of 1 finite number > 0, got \[5\.0, 5\.0, 5\.0, 5\.0, 5\.0\]"):
        NullSpaceImpedanceGains(D_nu=[5.0] * 5).matrices(n=7, m=6)  # the seed's literal 5 I_5


@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf")])
def test_gains_must_be_positive_definite(value):
    with pytest.raises(ValueError, match=r"controller\.gains\.K_I\[0\] must be a number > 0, got "):
        NullSpaceImpedanceGains(K_I=[value]).matrices(7, 6)


def test_batched_errors_equal_the_one_at_a_time_ones_at_every_angle():
    """`orientation_errors` (logs) equals `orientation_error` to rounding, including near π
    (where the quaternion comes from the diagonal, not the trace) and at zero error."""
    from nsimp_drake.control.orientation import (
        axis_angle_matrices,
        orientation_errors,
        quaternions,
    )

    rng = np.random.default_rng(3)
    axes = rng.normal(size=(600, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    angles = np.concatenate((rng.uniform(-np.pi, np.pi, 594), [0.0, 1e-9, np.pi - 1e-6,
                                                                np.pi - 1e-3, 3.0, -3.1]))
    R_d = axis_angle_matrices(axes, angles)
    for k in (0, 1, 595, 599):
        np.testing.assert_allclose(R_d[k], RotationMatrix(AngleAxis(angles[k], axes[k])).matrix(),
                                   atol=1e-15)
    R_e = axis_angle_matrices(axes[::-1], rng.uniform(-np.pi, np.pi, 600))
    R_e[:3] = R_d[:3]  # zero error
    R_e[594:] = np.eye(3)  # the error is R_d itself: angles up to π − 1e-6
    batched = orientation_errors(R_d, R_e)
    one_at_a_time = np.array([orientation_error(RotationMatrix(a), RotationMatrix(b))
                              for a, b in zip(R_d, R_e)])
    np.testing.assert_allclose(batched, one_at_a_time, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(batched[:3], 0.0)
    # The quaternions of the rotations themselves: Drake's ToQuaternion, w >= 0.
    np.testing.assert_allclose(quaternions(R_d), [RotationMatrix(R).ToQuaternion().wxyz()
                                                  for R in R_d], rtol=0, atol=1e-14)
