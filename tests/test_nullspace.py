"""Property tests of `nsimp_drake.control.nullspace` (DESIGN.md §2.1, §2.2, §2.4).

Two families of inputs:

- random matrices for general n (4..9) and m (1..n−1): J = U diag(σ) Vᵀ with a chosen
  scale and condition number, and a random SPD B with a chosen scale and condition
  number;
- the iiwa model (models/iiwa14/iiwa14.urdf, frame E 0.1 m beyond the flange), at
  configurations within the joint limits. Hypothesis likes 0 and the limits, so it
  visits q2 = 0 or q4 = 0 on its own; configurations where J itself loses rank are
  excluded (`assume`) from the properties that need full rank, and tested separately.

Tolerances are scale-aware: each identity's error is bounded by C · ε · (the condition
numbers its round-off depends on), ε the machine epsilon, C = 100 (1000 for the
determinant identities); `assert_small` records the constant actually needed, printed
at the end of the module with `-s` (it stays ≤ ~15).

The anchored basis for r > 1 is discontinuous where null(J) contains a direction
orthogonal to the anchor, a hypersurface that a motion crosses at isolated points. The
library refuses overlaps below 1e-3, so a sampled motion gets an error before it crosses
(`test_anchored_basis_does_not_jump_silently_between_nearby_configurations`); with the
1e-6 bound it had at first, Z jumped by a reflection silently.

The iiwa's special configurations (checked here, not assumed):
- q = 0 (arm straight up): J has rank 3 (axes 1, 3, 5, 7 coincide), a singularity of J
  itself, so every null-space basis must fail there, ours included.
- q4 = 0 (elbow stretched): rank(J) = 5, again a true singularity.
- q2 = 0 (axes 1 and 3 coincide): det(J[:, :6]) = 0 but rank(J) = 6. The seed's
  partition Z = [−J_a⁻¹ J_b; I] blows up there and its direction flips sign across it;
  the generalized cross product stays unit, smooth and full rank.
"""

from __future__ import annotations

import numpy as np
import pytest
from arm_model import DYNAMICS, LOWER, PLANT, UPPER
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from pydrake.autodiffutils import InitializeAutoDiff
from pydrake.multibody.tree import JacobianWrtVariable
from worst_observed import WorstObserved

from nsimp_drake.arms.dynamics import linear_first
from nsimp_drake.arms.model_file import END_EFFECTOR_FRAME_NAME
from nsimp_drake.control.gains import NullSpaceImpedanceGains
from nsimp_drake.control.law import NullSpaceImpedanceLaw
from nsimp_drake.control.nullspace import (
    NullSpaceBasis,
    central_difference_points,
    derivative_along,
    dynamically_consistent_inverse,
    extended_jacobian,
    extended_jacobian_inverse,
    generalized_cross_product,
    nullspace_coriolis,
    nullspace_inverse,
    nullspace_inverse_and_inertia,
)
from nsimp_drake.control.singularity import SingularityDamping, task_conditioning

EPS = np.finfo(float).eps
N = 7
V_MAX = 2.0  # [rad/s]

FAST = settings(max_examples=500, deadline=None,
                suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
SLOW = settings(max_examples=80, deadline=None,
                suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])


# ---------------------------------------------------------------------------- helpers


def sigma_min(A: np.ndarray) -> float:
    return float(np.linalg.svd(A, compute_uv=False)[-1])


def condition(A: np.ndarray) -> float:
    s = np.linalg.svd(A, compute_uv=False)
    return float(s[0] / s[-1])


def anchor_overlap(basis: NullSpaceBasis, J: np.ndarray) -> float:
    """σ_min(Z_refᵀ N Z_ref), the quantity NullSpaceBasis checks (1 for r = 1)."""
    if basis.r == 1:
        return 1.0
    reference = basis._reference
    projector = np.eye(basis.n) - np.linalg.pinv(J) @ J
    return sigma_min(reference.T @ projector @ reference)


def _bound(C: float, *factors: float) -> float:
    return C * EPS * float(np.prod(factors))


REPORT = WorstObserved("worst observed (errors as multiples of ε where marked):", 48, ".3g")
print_report = REPORT.printing_fixture()


def assert_small(value: float, what: str, C: float, *factors: float) -> None:
    """value ≤ C ε Π factors; records value / (ε Π factors), the C actually needed."""
    unit = _bound(1.0, *factors)
    key = f"{what} [value / (ε·factors), allowed {C:g}]"
    ratio = value / unit if unit > 0 else (0.0 if value == 0 else np.inf)
    REPORT.largest(key, ratio)
    assert value <= C * unit, f"{what}: {value:.3e} > {C:g} ε Π factors = {C * unit:.3e}"


def iiwa_J(q: np.ndarray, m: int) -> np.ndarray:
    return DYNAMICS.jacobian(q)[:m]


def seed_partition(J: np.ndarray) -> np.ndarray:
    """The seed's Z = [−J_a⁻¹ J_b; I] with J = [J_a J_b], J_a the first m columns."""
    m, n = J.shape
    return np.vstack((-np.linalg.solve(J[:, :m], J[:, m:]), np.eye(n - m)))


def within_limits(q: np.ndarray) -> np.ndarray:
    return np.clip(q, LOWER, UPPER)


def check_identities(J, B, basis, label, C=100.0):
    """J Z = 0, Zᵀ Z = I, Z# Z = I, Z# J# = 0, J J# = I, J_E [J# Z] = I, [J# Z] J_E = I,
    each to C ε times the condition numbers its round-off depends on (κ_J = cond(J),
    κ_B = cond(B), and 1/σ_min(Z_refᵀ N Z_ref) for the anchored basis). Over 6000 random
    problems the constant actually needed was ≤ 15 (Zᵀ Z), ≤ 8 (J Z), ≤ 5 (the others)."""

    def small(value, what, *factors):
        assert_small(value, f"{label}: {what}", C, *factors)

    m, n = J.shape
    r = n - m
    kJ, kB, overlap = condition(J), condition(B), anchor_overlap(basis, J)
    norm_J = np.linalg.norm(J, 2)
    Z = basis(J)
    Z_sharp = nullspace_inverse(Z, B)
    J_sharp = dynamically_consistent_inverse(J, B)
    assert Z.shape == (n, r) and Z_sharp.shape == (r, n) and J_sharp.shape == (n, m)
    small(np.linalg.norm(J @ Z, 2) / norm_J, "J Z", kJ / overlap)
    small(np.linalg.norm(Z.T @ Z - np.eye(r), 2), "Zᵀ Z − I", kJ / overlap)
    small(np.linalg.norm(Z_sharp @ Z - np.eye(r), 2), "Z# Z − I", kB / overlap)
    small(np.linalg.norm(Z_sharp @ J_sharp, 2) * norm_J, "Z# J#", kB, kJ**2 / overlap)
    small(np.linalg.norm(J @ J_sharp - np.eye(m), 2), "J J# − I", kB, kJ**2)
    J_E = extended_jacobian(J, Z_sharp)
    J_E_inv = extended_jacobian_inverse(J_sharp, Z)
    assert J_E.shape == J_E_inv.shape == (n, n)
    np.testing.assert_array_equal(J_E[:m], J)
    np.testing.assert_array_equal(J_E[m:], Z_sharp)
    np.testing.assert_array_equal(J_E_inv[:, :m], J_sharp)
    np.testing.assert_array_equal(J_E_inv[:, m:], Z)
    product = J_E @ J_E_inv  # blocks [[J J#, J Z], [Z# J#, Z# Z]], in their own units
    small(np.linalg.norm(product[:m, :m] - np.eye(m), 2), "J_E J_E⁻¹ (1,1)", kB, kJ**2)
    small(np.linalg.norm(product[:m, m:], 2) / norm_J, "J_E J_E⁻¹ (1,2)", kJ / overlap)
    small(np.linalg.norm(product[m:, :m], 2) * norm_J, "J_E J_E⁻¹ (2,1)", kB, kJ**2 / overlap)
    small(np.linalg.norm(product[m:, m:] - np.eye(r), 2), "J_E J_E⁻¹ (2,2)", kB / overlap)
    # The other order, J# J + Z Z# = I: two complementary (B-orthogonal) projectors.
    small(np.linalg.norm(J_E_inv @ J_E - np.eye(n), 2), "[J# Z] J_E − I", kB, kJ**2 / overlap)
    return Z, Z_sharp, J_sharp


# ---------------------------------------------------------------------------- strategies


def random_orthogonal(rng, n):
    Q, R = np.linalg.qr(rng.normal(size=(n, n)))
    return Q * np.sign(np.diag(R))


@st.composite
def general_problems(draw):
    """(J, B, basis) for random n, m, scales and condition numbers."""
    n = draw(st.integers(4, 9))
    m = draw(st.integers(1, n - 1))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    scale_J = 10.0 ** draw(st.floats(-2, 2))
    cond_J = 10.0 ** draw(st.floats(0, 3))
    scale_B = 10.0 ** draw(st.floats(-2, 2))
    cond_B = 10.0 ** draw(st.floats(0, 4))
    J = random_orthogonal(rng, m) @ np.diag(scale_J * np.geomspace(1.0, 1.0 / cond_J, m)) \
        @ random_orthogonal(rng, n)[:m]
    Q = random_orthogonal(rng, n)
    B = Q @ np.diag(scale_B * np.geomspace(1.0, cond_B, n)) @ Q.T
    B = 0.5 * (B + B.T)
    if n - m == 1:
        basis = NullSpaceBasis(n, m)
    else:
        # Anchor at a perturbed J, the perturbation relative to σ_min(J): from nearly the
        # same null space (1e-8) to one rotated by a large angle (1).
        relative = 10.0 ** draw(st.floats(-8, 0))
        noise = rng.normal(size=J.shape)
        J_reference = J + relative * sigma_min(J) * noise / np.linalg.norm(noise, 2)
        basis = NullSpaceBasis.anchored_at(J_reference)
    return J, B, basis


def iiwa_configurations():
    """q within the joint limits (Hypothesis favours 0 and the limits per joint)."""
    return st.tuples(*(st.floats(float(lo), float(hi)) for lo, hi in zip(LOWER, UPPER))).map(
        np.array
    )


def iiwa_configurations_with_special_joints():
    """As above, sometimes with q2 = 0, q4 = 0 or q6 = 0, or those joints near 0."""

    def special(args):
        q, joint, value = args
        q = q.copy()
        q[joint] = value
        return q

    near_zero = st.sampled_from([0.0, 1e-9, -1e-6, 1e-4, -1e-2])
    return st.one_of(
        iiwa_configurations(),
        st.tuples(iiwa_configurations(), st.sampled_from([1, 3, 5]), near_zero).map(special),
    )


def velocities():
    return hnp.arrays(np.float64, N, elements=st.floats(-V_MAX, V_MAX))


# ------------------------------------------------------- identities, random matrices


@FAST
@given(general_problems())
def test_identities_for_random_matrices(problem):
    J, B, basis = problem
    if anchor_overlap(basis, J) < basis.min_singular_value:
        with pytest.raises(np.linalg.LinAlgError, match="re-anchor"):
            basis(J)
        return
    check_identities(J, B, basis, f"random n, m (r {'= 1' if basis.r == 1 else '> 1'})")


@FAST
@given(general_problems(), st.floats(-3, 3))
def test_dynamically_consistent_inverse_is_pinv_for_isotropic_B(problem, log_c):
    J, _, _ = problem
    n = J.shape[1]
    J_sharp = dynamically_consistent_inverse(J, 10.0**log_c * np.eye(n))
    J_pinv = np.linalg.pinv(J)
    assert_small(np.linalg.norm(J_sharp - J_pinv, 2) / np.linalg.norm(J_pinv, 2),
                 "J# − J⁺ for B = c I", 100.0, condition(J) ** 2)


# ------------------------------------------------------------ identities, the iiwa


@FAST
@given(iiwa_configurations_with_special_joints(), st.sampled_from([6, 3]),
       hnp.arrays(np.float64, N, elements=st.floats(-0.3, 0.3)))
def test_identities_on_the_iiwa(q, m, offset):
    J = iiwa_J(q, m)
    assume(sigma_min(J) > 1e-3)
    if m == 6:
        basis = NullSpaceBasis(N, 6)
    else:
        J_reference = iiwa_J(within_limits(q + offset), 3)
        assume(sigma_min(J_reference) > 1e-3)
        basis = NullSpaceBasis.anchored_at(J_reference)
        assume(anchor_overlap(basis, J) > basis.min_singular_value)
    check_identities(J, DYNAMICS.mass_matrix(q), basis, f"iiwa m = {m}")


def test_moore_penrose_pseudo_inverse_breaks_the_extended_jacobian_inverse():
    """With J⁺ = pinv(J) instead of J#, Z# J⁺ is O(1..10), not 0 (DESIGN §2.2).

    On 50 seeded configurations ‖Z# J#‖ ≤ 1e-11 (observed 8e-14) while ‖Z# J⁺‖ ≥ 0.1
    (observed 0.41 .. 9.2, median 2.4),
    and J_E [J⁺ Z] is visibly not the identity.
    """
    rng = np.random.default_rng(7)
    basis = NullSpaceBasis(N, 6)
    with_pinv, with_sharp = [], []
    for _ in range(50):
        q = rng.uniform(LOWER, UPPER)
        J, B = iiwa_J(q, 6), DYNAMICS.mass_matrix(q)
        if sigma_min(J) < 1e-3:
            continue
        Z = basis(J)
        Z_sharp = nullspace_inverse(Z, B)
        J_pinv = np.linalg.pinv(J)
        with_sharp.append(np.linalg.norm(Z_sharp @ dynamically_consistent_inverse(J, B), 2))
        with_pinv.append(np.linalg.norm(Z_sharp @ J_pinv, 2))
        J_E = extended_jacobian(J, Z_sharp)
        assert np.linalg.norm(J_E @ extended_jacobian_inverse(J_pinv, Z) - np.eye(N), 2) > 0.1
    assert len(with_pinv) >= 45
    assert max(with_sharp) < 1e-11
    REPORT["‖Z# J#‖ max (50 configurations)"] = max(with_sharp)
    REPORT["‖Z# J⁺‖ min (50 configurations)"] = min(with_pinv)
    REPORT["‖Z# J⁺‖ median (50 configurations)"] = float(np.median(with_pinv))
    REPORT["‖Z# J⁺‖ max (50 configurations)"] = max(with_pinv)
    assert min(with_pinv) > 0.1
    assert np.median(with_pinv) > 1.0 and max(with_pinv) > 5.0


# -------------------------------------------------------- full rank, m = 6 (r = 1)


@FAST
@given(iiwa_configurations_with_special_joints())
def test_cross_product_basis_is_full_rank_wherever_J_is(q):
    """‖z‖ = 1 and the singular values of [Jᵀ Z] are those of J plus a 1, so the
    smallest is min(σ_min(J), 1): Z never degrades before J does."""
    J = iiwa_J(q, 6)
    s_J = np.linalg.svd(J, compute_uv=False)
    assume(s_J[-1] > 1e-6)
    Z = NullSpaceBasis(N, 6)(J)
    assert Z.shape == (N, 1)
    assert abs(np.linalg.norm(Z) - 1.0) <= 4 * EPS
    assert_small(np.linalg.norm(J @ Z), "cross product, iiwa: J z", 100.0, s_J[0] / s_J[-1], s_J[0])
    s_JtZ = np.linalg.svd(np.hstack((J.T, Z)), compute_uv=False)
    expected = np.sort(np.append(s_J, 1.0))[::-1]
    np.testing.assert_allclose(s_JtZ, expected, rtol=1e-9, atol=_bound(100.0, s_J[0] / s_J[-1]))
    assert s_JtZ[-1] >= (1 - 1e-9) * min(s_J[-1], 1.0)


def q_with(rng, **joints):
    q = rng.uniform(LOWER, UPPER)
    for name, value in joints.items():
        q[int(name[1:]) - 1] = value
    return q


def test_zero_configuration_and_stretched_elbow_are_singularities_of_J():
    """q = 0 (rank 3) and q4 = 0 (rank 5) are singular for J itself: ours raises there."""
    basis = NullSpaceBasis(N, 6)
    s = np.linalg.svd(iiwa_J(np.zeros(N), 6), compute_uv=False)
    assert s[2] > 0.4 and s[3] < 1e-12
    with pytest.raises(np.linalg.LinAlgError, match="lost rank"):
        basis(iiwa_J(np.zeros(N), 6))
    rng = np.random.default_rng(4)
    for _ in range(5):
        J = iiwa_J(q_with(rng, q4=0.0), 6)
        s = np.linalg.svd(J, compute_uv=False)
        assert s[4] > 1e-3 and s[5] < 1e-12
        with pytest.raises(np.linalg.LinAlgError, match="lost rank"):
            basis(J)


def test_seed_partition_fails_at_q2_zero_where_ours_is_fine():
    """At q2 = 0 the first 6 columns of J are singular while rank(J) = 6. The seed's
    partition blows up (‖Z‖ ~ 1/|q2|) and its direction flips across q2 = 0; the
    generalized cross product stays unit, continuous and orthogonal to J."""
    rng = np.random.default_rng(11)
    basis = NullSpaceBasis(N, 6)
    found = 0
    for _ in range(20):
        q = q_with(rng, q2=0.0)
        J = iiwa_J(q, 6)
        if sigma_min(J) < 0.01:  # keep the ones where J is clearly full rank
            continue
        found += 1
        J_a = J[:, :6]
        assert abs(np.linalg.det(J_a)) <= 1e-12 * np.prod(np.linalg.norm(J_a, axis=0))
        assert sigma_min(J_a) < 1e-12
        # Ours at q2 = 0: unit, orthogonal to J, and [Jᵀ Z] as well conditioned as J.
        z = basis(J)
        assert abs(np.linalg.norm(z) - 1) < 1e-15 and np.linalg.norm(J @ z) < 1e-13
        assert sigma_min(np.hstack((J.T, z))) >= (1 - 1e-9) * min(sigma_min(J), 1.0)
        # The seed's partition at q2 = ±1e-6: huge, and pointing in opposite directions.
        z_seed, z_ours = {}, {}
        for sign in (-1.0, 1.0):
            q_side = q.copy()
            q_side[1] = sign * 1e-6
            J_side = iiwa_J(q_side, 6)
            z_seed[sign] = seed_partition(J_side)[:, 0]
            z_ours[sign] = basis(J_side)[:, 0]
            assert np.linalg.norm(z_seed[sign]) > 1e4
        cosine_seed = (z_seed[-1] @ z_seed[1]
                       / (np.linalg.norm(z_seed[-1]) * np.linalg.norm(z_seed[1])))
        assert cosine_seed < -0.999  # the seed's basis flips sign across q2 = 0
        assert z_ours[-1] @ z_ours[1] > 0.999  # ours does not
        assert np.linalg.norm(z_ours[1] - z[:, 0]) < 1e-4
        # Exactly at q2 = 0 the partition is singular or astronomically large.
        try:
            assert np.linalg.norm(seed_partition(J)) > 1e10
        except np.linalg.LinAlgError:
            pass
        # Away from q2 = 0 the two bases agree up to normalization and sign.
        q_far = q.copy()
        q_far[1] = 0.5
        J_far = iiwa_J(q_far, 6)
        z_seed_far = seed_partition(J_far)[:, 0]
        assert abs(abs(z_seed_far @ basis(J_far)[:, 0]) / np.linalg.norm(z_seed_far) - 1) < 1e-12
    assert found >= 10


# --------------------------------------------------------- anchored basis, m = 3 (r = 4)


@FAST
@given(iiwa_configurations(), hnp.arrays(np.float64, N, elements=st.floats(-0.3, 0.3)))
def test_anchored_basis_near_its_reference(q_reference, offset):
    """Within 0.3 rad of q_ref (σ_min(J_ref) ≥ 0.05) the anchored basis is orthonormal,
    annihilated by J and full rank, and it equals the anchor at q_ref itself."""
    J_reference = iiwa_J(q_reference, 3)
    assume(sigma_min(J_reference) >= 0.05)
    basis = NullSpaceBasis.anchored_at(J_reference)
    assert (basis.n, basis.m, basis.r) == (N, 3, 4)
    Z_reference = basis(J_reference)
    np.testing.assert_allclose(Z_reference.T @ Z_reference, np.eye(4), atol=1e-14)
    assert np.linalg.norm(J_reference @ Z_reference) < 1e-14
    q = within_limits(q_reference + offset)
    J = iiwa_J(q, 3)
    assume(sigma_min(J) > 1e-3)
    overlap = anchor_overlap(basis, J)
    REPORT["anchored near q_ref: smallest overlap σ_min(S)"] = min(
        REPORT.get("anchored near q_ref: smallest overlap σ_min(S)", 1.0), overlap)
    if overlap < basis.min_singular_value:  # documented: the anchor is too far
        with pytest.raises(np.linalg.LinAlgError, match="re-anchor"):
            basis(J)
        return
    Z = basis(J)
    assert Z.shape == (N, 4)
    kJ = condition(J)
    assert_small(np.linalg.norm(Z.T @ Z - np.eye(4), 2), "anchored near q_ref: Zᵀ Z − I",
                 100.0, kJ / overlap)
    assert_small(np.linalg.norm(J @ Z, 2) / np.linalg.norm(J, 2), "anchored near q_ref: J Z",
                 100.0, kJ / overlap)
    s_JtZ = np.linalg.svd(np.hstack((J.T, Z)), compute_uv=False)
    assert s_JtZ[-1] >= (1 - 1e-9) * min(sigma_min(J), 1.0)
    # The orthonormal basis of null(J) closest to the anchor: Zᵀ Z_ref is symmetric PD.
    overlap_matrix = Z.T @ Z_reference
    np.testing.assert_allclose(overlap_matrix, overlap_matrix.T, atol=1e-12)
    assert np.linalg.eigvalsh(0.5 * (overlap_matrix + overlap_matrix.T))[0] > 0


def test_anchored_basis_never_gives_up_within_0p3_rad_of_a_regular_reference():
    """500 seeded (q_ref, q) pairs, |q − q_ref|∞ ≤ 0.3, σ_min(J_ref) ≥ 0.05: the overlap
    σ_min(Z_refᵀ N Z_ref) stays above `min_singular_value` (1e-3), where the basis
    raises (observed minimum 0.0325)."""
    rng = np.random.default_rng(13)
    overlaps = []
    while len(overlaps) < 500:
        q_reference = rng.uniform(LOWER, UPPER)
        J_reference = iiwa_J(q_reference, 3)
        if sigma_min(J_reference) < 0.05:
            continue
        basis = NullSpaceBasis.anchored_at(J_reference)
        J = iiwa_J(within_limits(q_reference + rng.uniform(-0.3, 0.3, N)), 3)
        overlaps.append(anchor_overlap(basis, J))
        Z = basis(J)
        assert np.linalg.norm(Z.T @ Z - np.eye(4)) < 1e-10 and np.linalg.norm(J @ Z) < 1e-10
    REPORT["anchored, 500 seeded pairs: smallest overlap"] = min(overlaps)
    assert min(overlaps) > basis.min_singular_value


# ----------------------------------------------------------- continuity along a motion


@st.composite
def smooth_paths(draw, amplitude):
    """500 samples of q(t) = q0 + Σ_k A_k sin(ω_k t + φ_k), t ∈ [0, 1], within the limits."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    A = rng.uniform(-amplitude, amplitude, (3, N))
    omega = rng.uniform(0.5, 4 * np.pi, 3)
    phase = rng.uniform(0, 2 * np.pi, (3, N))
    reach = np.abs(A).sum(axis=0)
    q0 = rng.uniform(LOWER + reach, UPPER - reach)
    t = np.linspace(0.0, 1.0, 500)
    return q0 + np.einsum("kj,tkj->tj", A, np.sin(omega[None, :, None] * t[:, None, None] + phase))


def check_continuity(path, m, basis, constant):
    Js = [iiwa_J(q, m) for q in path]
    s_min = np.array([sigma_min(J) for J in Js])
    assume(s_min.min() > 0.01)  # through a singularity z legitimately passes through 0
    overlaps = np.array([anchor_overlap(basis, J) for J in Js])
    # r > 1: where null(J) meets the anchor's orthogonal complement (a hypersurface,
    # which a path crosses at isolated points) the anchored basis is discontinuous; see
    # test_anchored_basis_does_not_jump_silently_between_nearby_configurations.
    assume(overlaps.min() > 1e-3)
    Zs = [basis(J) for J in Js]
    for k in range(len(path) - 1):
        inner = Zs[k].T @ Zs[k + 1]
        assert np.linalg.det(inner) > 0.5, f"sign flip / jump of Z between samples {k} and {k + 1}"
        assert np.all(np.linalg.eigvalsh(0.5 * (inner + inner.T)) > 0.5)
        # Lipschitz-like: ‖ΔZ‖ ≤ c ‖ΔJ‖ / (σ_min(J) √σ_min(Z_refᵀ N Z_ref)).
        step_J = np.linalg.norm(Js[k + 1] - Js[k], 2)
        local = min(s_min[k], s_min[k + 1]) * np.sqrt(min(overlaps[k], overlaps[k + 1]))
        step_Z = np.linalg.norm(Zs[k + 1] - Zs[k], 2)
        assert step_Z <= constant * step_J / local + 1e-12, (k, step_Z, step_J, local)
    return Zs


@SLOW
@given(smooth_paths(amplitude=0.4))
def test_cross_product_basis_has_no_sign_flips_along_a_motion(path):
    """r = 1: consecutive z's have positive inner product; ‖Δz‖ ≤ 1.5 ‖ΔJ‖/σ_min(J)
    (first order: ż = −J⁺ J̇ z, so ‖ż‖ ≤ ‖J̇‖/σ_min(J); observed ≤ 0.15)."""
    Zs = check_continuity(path, 6, NullSpaceBasis(N, 6), constant=1.5)
    assert all(Zs[k][:, 0] @ Zs[k + 1][:, 0] > 0 for k in range(len(Zs) - 1))


@SLOW
@given(smooth_paths(amplitude=0.1))
def test_anchored_basis_is_continuous_along_a_motion(path):
    """r = 4, anchored at the path's start; the path stays within 0.3 rad of it.
    det(Z_kᵀ Z_{k+1}) > 0 (no reflection) and ‖ΔZ‖ ≤ 4 ‖ΔJ‖/(σ_min(J) √σ_min(S)) (N is
    2/σ_min(J)-Lipschitz in J, the polar factor 1/σ_min(N Z_ref); observed ≤ 0.9)."""
    J_start = iiwa_J(path[0], 3)
    assume(sigma_min(J_start) > 0.01)
    check_continuity(path, 3, NullSpaceBasis.anchored_at(J_start), constant=4.0)


# A motion that crosses, 0.16 rad from the anchor and with J full rank (σ_min ≈ 0.0155),
# a configuration where null(J) contains a direction orthogonal to span(Z_ref). Found by
# test_anchored_basis_is_continuous_along_a_motion (sampled path, samples 372 and 373).
CROSSING_Q_REF = np.array(
    [-2.494635, 0.027828, -1.667296, -0.55163, -2.68947, -0.169517, -2.562709])
CROSSING_Q_A = np.array(
    [-2.453055, -0.06765, -1.576343, -0.609019, -2.617194, -0.010876, -2.594813])
CROSSING_Q_B = np.array(
    [-2.453406, -0.066527, -1.577103, -0.610132, -2.616851, -0.009429, -2.594566])


def test_the_crossing_configuration_is_what_it_seems():
    """Facts behind the next test: q_a, q_b are 1.4e-3 rad apart, J is full rank all the
    way between them, the overlap at both ends is above 1e-6 (the bound the library first
    used, which let them pass) but below 1e-3, and on the segment between them it drops
    to ~1e-11."""
    basis = NullSpaceBasis.anchored_at(iiwa_J(CROSSING_Q_REF, 3))
    assert np.abs(CROSSING_Q_B - CROSSING_Q_A).max() < 2e-3
    assert np.abs(CROSSING_Q_A - CROSSING_Q_REF).max() < 0.2
    segment = [CROSSING_Q_A + x * (CROSSING_Q_B - CROSSING_Q_A) for x in np.linspace(0, 1, 501)]
    assert min(sigma_min(iiwa_J(q, 3)) for q in segment) > 0.015
    assert anchor_overlap(basis, iiwa_J(CROSSING_Q_A, 3)) > 10 * 1e-6
    assert anchor_overlap(basis, iiwa_J(CROSSING_Q_B, 3)) > 5 * 1e-6
    assert max(anchor_overlap(basis, iiwa_J(q, 3)) for q in (CROSSING_Q_A, CROSSING_Q_B)) < 1e-3
    assert min(anchor_overlap(basis, iiwa_J(q, 3)) for q in segment) < 1e-9


def test_anchored_basis_does_not_jump_silently_between_nearby_configurations():
    """Either an error, or bases related by a rotation (not a reflection)."""
    basis = NullSpaceBasis.anchored_at(iiwa_J(CROSSING_Q_REF, 3))
    try:
        Z_a = basis(iiwa_J(CROSSING_Q_A, 3))
        Z_b = basis(iiwa_J(CROSSING_Q_B, 3))
    except np.linalg.LinAlgError:
        return  # an error is an acceptable answer
    # With the 1e-6 bound: det(Z_aᵀ Z_b) = −0.9999, a reflection, ‖Z_a − Z_b‖ ≈ 2.
    assert np.linalg.det(Z_a.T @ Z_b) > 0.5


# --------------------------------------------------------------------- Ż# and Ḃ


_PLANT_AD = PLANT.ToAutoDiffXd()
_CONTEXT_AD = _PLANT_AD.CreateDefaultContext()
_FRAME_E_AD = _PLANT_AD.GetFrameByName(END_EFFECTOR_FRAME_NAME)


def _rate_along(values_ad) -> np.ndarray:
    return np.vectorize(lambda x: x.derivatives()[0] if x.derivatives().size else 0.0,
                        otypes=[float])(values_ad)


def autodiff_rates(q, v):
    """(Ḃ, J̇) along q̇ = v, exactly, from Drake's AutoDiffXd plant (J linear first)."""
    _PLANT_AD.SetPositions(_CONTEXT_AD, InitializeAutoDiff(q, v[:, None]).ravel())
    B_dot = _rate_along(_PLANT_AD.CalcMassMatrix(_CONTEXT_AD))
    J_dot = _rate_along(_PLANT_AD.CalcJacobianSpatialVelocity(
        _CONTEXT_AD, JacobianWrtVariable.kV, _FRAME_E_AD, np.zeros(3),
        _PLANT_AD.world_frame(), _PLANT_AD.world_frame()))
    return B_dot, linear_first(J_dot)


def _determinant_rate(A, A_dot):
    """d det(A) = Σ_k det(A with row k replaced by row k of Ȧ) (multilinearity)."""
    return sum(np.linalg.det(np.vstack((A[:k], A_dot[k:k + 1], A[k + 1:])))
               for k in range(A.shape[0]))


def _inverse_sqrt_rate(S, S_dot):
    """d S^(-1/2) by the Daleckii–Krein formula in S's eigenbasis."""
    s, U = np.linalg.eigh(S)
    f = s**-0.5
    K = np.empty((len(s), len(s)))
    for i in range(len(s)):
        for j in range(len(s)):
            close = abs(s[i] - s[j]) <= 1e-8 * s[i]
            K[i, j] = -0.5 * s[i] ** -1.5 if close else (f[i] - f[j]) / (s[i] - s[j])
    return U @ ((U.T @ S_dot @ U) * K) @ U.T


def analytic_basis_and_rate(J, J_dot, anchor=None):
    """(Z, Ż) by the product rule: r = 1 from the minors, r > 1 from Z = N R S^(-1/2)."""
    n = J.shape[1]
    if anchor is None:
        z = generalized_cross_product(J)
        z_dot = np.array([
            (-1.0) ** i * _determinant_rate(np.delete(J, i, 1), np.delete(J_dot, i, 1))
            for i in range(n)
        ])
        norm = np.linalg.norm(z)
        unit = z / norm
        return unit[:, None], ((z_dot - unit * (unit @ z_dot)) / norm)[:, None]
    J_pinv = np.linalg.pinv(J)
    projector = np.eye(n) - J_pinv @ J
    A = J_pinv @ J_dot @ projector
    projector_dot = -(A + A.T)  # d(J⁺J) = J⁺ J̇ N + (J⁺ J̇ N)ᵀ for full row rank J
    Y, Y_dot = projector @ anchor, projector_dot @ anchor
    S, S_dot = anchor.T @ Y, anchor.T @ Y_dot
    s, U = np.linalg.eigh(S)
    X = U @ np.diag(s**-0.5) @ U.T
    return Y @ X, Y_dot @ X + Y @ _inverse_sqrt_rate(S, S_dot)


def analytic_Z_sharp_rate(Z, Z_dot, B, B_dot):
    """d/dt of Z# = (Zᵀ B Z)⁻¹ Zᵀ B."""
    S = Z.T @ B @ Z
    Z_sharp = np.linalg.solve(S, Z.T @ B)
    S_dot = Z_dot.T @ B @ Z + Z.T @ B_dot @ Z + Z.T @ B @ Z_dot
    return np.linalg.solve(S, Z_dot.T @ B + Z.T @ B_dot) - np.linalg.solve(S, S_dot @ Z_sharp)


def richardson_diagonal(function, q, v, h0, levels=5):
    """Diagonal of the Richardson tableau of central differences along v with steps
    h0 / 2^k (orders 2, 4, 6, 8, 10)."""
    speed = np.linalg.norm(v)
    u = v / speed
    rows = []
    for k in range(levels):
        h = h0 / 2**k
        row = [(function(q + h * u) - function(q - h * u)) * speed / (2 * h)]
        for j in range(1, k + 1):
            row.append(row[j - 1] + (row[j - 1] - rows[k - 1][j - 1]) / (4**j - 1))
        rows.append(row)
    return [row[-1] for row in rows], [row[0] for row in rows]


def make_law(m, q, offset):
    """The law as the controller builds it (with the singularity damping), at a state where
    the damping does not act: below its threshold the law uses the damped basis, which
    test_singularity_robust_law.py checks against its own reference."""
    J = iiwa_J(q, m)
    assume(task_conditioning(J, np.linalg.inv(DYNAMICS.mass_matrix(q)))
           >= SingularityDamping().threshold)
    if m == 6:
        return NullSpaceImpedanceLaw(DYNAMICS, NullSpaceImpedanceGains(), task_dimension=6,
                                     singularity=SingularityDamping()), None
    J_reference = iiwa_J(within_limits(q + offset), 3)
    assume(sigma_min(J_reference) > 0.02)
    basis = NullSpaceBasis.anchored_at(J_reference)
    assume(anchor_overlap(basis, J) > 0.05)
    law = NullSpaceImpedanceLaw(DYNAMICS, NullSpaceImpedanceGains(), task_dimension=3, basis=basis,
                                singularity=SingularityDamping())
    return law, basis(J_reference)  # = the orthonormalized anchor R of Z = N R S^(-1/2)


def max_abs(x):
    return float(np.max(np.abs(x)))


def Z_sharp_and_B(law, q):
    """[Z#(q); B(q)] (r + n, n) as the law computes them (its null_space_terms at rest)."""
    return np.vstack((law.null_space_terms(q, np.zeros(N)).Z_sharp, DYNAMICS.mass_matrix(q)))


def law_rates(law, q, v):
    """[Ż#; Ḃ] (r + n, n): the rates the law's evaluate uses, from its null_space_terms."""
    terms = law.null_space_terms(q, v)
    return np.vstack((terms.Z_sharp_dot, terms.B_dot))


@SLOW
@given(iiwa_configurations(), velocities(), st.sampled_from([6, 3]),
       hnp.arrays(np.float64, N, elements=st.floats(-0.3, 0.3)))
def test_Z_sharp_rate_and_B_rate_against_references(q, v, m, offset):
    """law.null_space_terms(q, v) — the law's own Ż# and Ḃ — against
    (a) the product rule on Drake's AutoDiffXd Ḃ and J̇ (exact up to round-off), and
    (b) Richardson extrapolation of central differences (order 10), which is shown to
    converge to (a): the plain differences at order h², the extrapolated ones to ≤ 1e-10.
    Agreement of the law's derivative: ≤ 1e-8 of each term's scale where σ_min(J) ≥ 0.05,
    loosening as 1/σ_min² below that (it is a fixed-step central difference).
    Only where σ_min(J B^-1/2) is above the damping threshold (see `make_law`)."""
    speed = np.linalg.norm(v)
    assume(speed > 1e-3)
    J = iiwa_J(q, m)
    s = sigma_min(J)
    assume(s > 0.02)
    law, anchor = make_law(m, q, offset)
    r = N - m
    rates = law_rates(law, q, v)
    assert rates.shape == (r + N, N)
    Z_sharp_dot, B_dot = rates[:r], rates[r:]

    # (a) analytic reference.
    B = DYNAMICS.mass_matrix(q)
    B_dot_ref, J_dot = autodiff_rates(q, v)
    Z, Z_dot = analytic_basis_and_rate(J, J_dot[:m], anchor)
    np.testing.assert_allclose(Z, law.basis(J), atol=1e-12)  # same basis as the library's
    Z_sharp_dot_ref = analytic_Z_sharp_rate(Z, Z_dot, B, B_dot_ref)
    reference = np.vstack((Z_sharp_dot_ref, B_dot_ref))

    # Scales: a rate can vanish (e.g. both vanish along v = e1, a rotation of the whole
    # arm about the base axis), so each is measured against max(|rate|, |value| ‖v‖).
    values = Z_sharp_and_B(law, q)
    scale_Z = max(max_abs(Z_sharp_dot_ref), max_abs(values[:r]) * speed)
    scale_B = max(max_abs(B_dot_ref), max_abs(values[r:]) * speed)
    scale = max(scale_Z, scale_B)
    # The law's batched rates are the plain central difference of its Z#(q) and B(q), up to
    # the rounding of Z# (amplified by |q̇| / 2h).
    plain_difference = derivative_along(lambda x: Z_sharp_and_B(law, x), q, v, law.derivative_step)
    assert max_abs(rates - plain_difference) <= 1e-10 * scale

    # (b) Richardson, with a first step well inside the region where J keeps full rank.
    extrapolated, plain = richardson_diagonal(lambda x: Z_sharp_and_B(law, x), q, v,
                                              h0=min(0.05, 0.25 * s))
    errors = [max_abs(x - reference) / scale for x in extrapolated]
    plain_errors = [max_abs(x - reference) / scale for x in plain]
    REPORT.largest("richardson (final level) vs analytic", errors[-1])
    assert errors[-1] <= 1e-10, errors
    for k in range(len(errors) - 1):  # each level gains two orders, down to round-off
        assert errors[k + 1] < errors[k] or errors[k + 1] < 1e-10, errors
    if plain_errors[0] > 1e-8:  # truncation dominates: the error falls at order h²
        assert 2.5 < plain_errors[0] / plain_errors[1] < 6.0, plain_errors

    # The law's derivative (step 1e-5) against the reference. Its error is truncation,
    # O(h²) relative to the rate's own curvature, which grows near singularities of J:
    # 1e-8 for σ_min(J) ≥ 0.05, then ∝ 1/σ_min² (observed 1.2e-8 at σ_min = 0.023).
    tolerance = 1e-8 * max(1.0, (0.05 / s) ** 2)
    error_Z = max_abs(Z_sharp_dot - Z_sharp_dot_ref) / scale_Z
    error_Zv = max_abs(Z_sharp_dot @ v - Z_sharp_dot_ref @ v) / (scale_Z * np.abs(v).sum())
    error_B = max_abs(B_dot - B_dot_ref) / scale_B
    for what, error in [("Ż#", error_Z), ("Ż# q̇", error_Zv), ("Ḃ", error_B)]:
        key = f"derivative_along {what} (m = {m})"
        REPORT.largest(key, error)
        assert error <= tolerance, (what, error, tolerance)
    assert max_abs(extrapolated[-1][r:] - B_dot_ref) <= 1e-10 * scale_B


def test_Z_sharp_rate_with_a_function_built_from_the_pieces():
    """The same check without the law: Z#(q) from NullSpaceBasis and nullspace_inverse."""
    rng = np.random.default_rng(3)
    basis = NullSpaceBasis(N, 6)

    def Z_sharp(q):
        return nullspace_inverse(basis(iiwa_J(q, 6)), DYNAMICS.mass_matrix(q))

    checked = 0
    while checked < 5:
        q, v = rng.uniform(LOWER, UPPER), rng.uniform(-V_MAX, V_MAX, N)
        J = iiwa_J(q, 6)
        if sigma_min(J) < 0.02:
            continue
        B_dot, J_dot = autodiff_rates(q, v)
        Z, Z_dot = analytic_basis_and_rate(J, J_dot[:6])
        reference = analytic_Z_sharp_rate(Z, Z_dot, DYNAMICS.mass_matrix(q), B_dot)
        assert max_abs(derivative_along(Z_sharp, q, v) - reference) <= 1e-8 * max_abs(reference)
        checked += 1


def test_derivative_along_returns_zeros_for_zero_velocity():
    law = NullSpaceImpedanceLaw(DYNAMICS, NullSpaceImpedanceGains(), task_dimension=6)
    q = np.array([0.3, 0.5, -0.2, -1.2, 0.4, 0.8, -0.1])
    rates = derivative_along(lambda x: Z_sharp_and_B(law, x), q, np.zeros(N))
    assert rates.shape == (1 + N, N)
    np.testing.assert_array_equal(rates, 0.0)
    np.testing.assert_array_equal(law_rates(law, q, np.zeros(N)), 0.0)


@FAST
@given(hnp.arrays(np.float64, 5, elements=st.floats(-10, 10)),
       hnp.arrays(np.float64, 5, elements=st.floats(-10, 10)))
def test_derivative_along_is_exact_for_quadratics_and_linear_in_v(q, v):
    def f(x):
        return np.outer(x, x) + 3.0 * x[:, None]

    expected = np.outer(q, v) + np.outer(v, q) + 3.0 * v[:, None]
    scale = 1.0 + np.abs(q).max() * np.abs(v).max() + 3 * np.abs(v).max()
    np.testing.assert_allclose(derivative_along(f, q, v), expected, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(derivative_along(f, q, -2.0 * v), -2.0 * derivative_along(f, q, v),
                               rtol=0, atol=1e-12 * scale)


# ------------------------------------------------------------------------- errors


def test_basis_rejects_bad_arguments():
    with pytest.raises(ValueError, match="0 < m < n"):
        NullSpaceBasis(7, 7)
    with pytest.raises(ValueError, match="0 < m < n"):
        NullSpaceBasis(7, 8)
    with pytest.raises(ValueError, match="0 < m < n"):
        NullSpaceBasis(7, 0)
    with pytest.raises(ValueError, match="reference_basis"):
        NullSpaceBasis(7, 3)
    with pytest.raises(ValueError, match=r"shape \(7, 4\)"):
        NullSpaceBasis(7, 3, reference_basis=np.eye(7)[:, :3])
    basis = NullSpaceBasis(7, 6)
    for shape in [(6, 6), (5, 7), (7, 6), (6, 8)]:
        with pytest.raises(ValueError, match=r"J must have shape \(6, 7\)"):
            basis(np.ones(shape))
    with pytest.raises(ValueError, match=r"J must have shape \(3, 7\)"):
        NullSpaceBasis(7, 3, reference_basis=np.eye(7)[:, :4])(np.ones((6, 7)))
    with pytest.raises(ValueError, match=r"\(n-1, n\)"):
        generalized_cross_product(np.ones((5, 7)))


def test_basis_raises_when_J_loses_rank():
    basis = NullSpaceBasis(4, 3)
    J = np.array([[1.0, 2.0, 0.0, 1.0], [0.0, 1.0, 1.0, 0.0], [1.0, 2.0, 0.0, 1.0]])
    with pytest.raises(np.linalg.LinAlgError, match="lost rank"):
        basis(J)
    with pytest.raises(np.linalg.LinAlgError, match="lost rank"):
        basis(1e-3 * J)  # the test is relative to J's scale
    J[2, 3] += 1e-6  # barely full rank: still a valid, orthogonal, unit basis
    z = basis(J)
    assert abs(np.linalg.norm(z) - 1) < 1e-15 and np.linalg.norm(J @ z) < 1e-9


def test_anchored_basis_raises_when_null_space_is_orthogonal_to_anchor():
    J_reference = np.hstack((np.eye(2), np.zeros((2, 2))))  # null = span(e3, e4)
    basis = NullSpaceBasis.anchored_at(J_reference)
    J = np.hstack((np.zeros((2, 2)), np.eye(2)))  # null = span(e1, e2)
    with pytest.raises(np.linalg.LinAlgError, match="re-anchor"):
        basis(J)


# ------------------------------------------------------- generalized cross product

# Entries 0 or of magnitude in [1e-20, 10]: products of up to 9 of them stay normal.
NORMAL_ENTRIES = st.floats(-10, 10).map(lambda x: 0.0 if abs(x) < 1e-20 else x)


@FAST
@given(st.integers(2, 9).flatmap(
    lambda n: hnp.arrays(np.float64, (n - 1, n), elements=NORMAL_ENTRIES)))
def test_generalized_cross_product_cauchy_binet(J):
    """J z = 0, ‖z‖² = det(J Jᵀ) (Cauchy–Binet) and det([zᵀ; J]) = ‖z‖² ≥ 0."""
    z = generalized_cross_product(J)
    n = J.shape[1]
    assert z.shape == (n,)
    volume_bound = np.prod(np.linalg.norm(J, axis=1)) + 1e-300  # Hadamard: ‖z‖ ≤ this
    assert_small(np.linalg.norm(J @ z), "generalized_cross_product: J z", 1000.0,
                 np.linalg.norm(J, 2), volume_bound)
    with np.errstate(divide="ignore", invalid="ignore"):  # det of an exactly singular J Jᵀ
        gram = np.linalg.det(J @ J.T)
        oriented = np.linalg.det(np.vstack((z, J)))
    assert_small(abs(z @ z - gram), "Cauchy–Binet ‖z‖² − det(J Jᵀ)", 1000.0, volume_bound**2)
    assert_small(abs(oriented - z @ z), "det([zᵀ; J]) − ‖z‖²", 1000.0, volume_bound**2)


def test_generalized_cross_product_small_cases():
    np.testing.assert_allclose(generalized_cross_product(np.array([[3.0, 5.0]])), [5.0, -3.0],
                               rtol=4 * EPS)
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=3), rng.normal(size=3)
    np.testing.assert_allclose(generalized_cross_product(np.vstack((a, b))), np.cross(a, b),
                               atol=1e-15)
    np.testing.assert_allclose(generalized_cross_product(np.eye(7)[:6]), np.eye(7)[6] * 1.0,
                               atol=0)


# ------------------------------------------------- the pieces the fast law is made of


def test_stacked_basis_and_inverse_equal_one_matrix_at_a_time():
    """A stack (3, m, n) gives, matrix by matrix, the numbers of single calls (bit for bit for
    r = 1), and a lost rank anywhere in the stack is refused (r = 1)."""
    rng = np.random.default_rng(4)
    for m in (6, 3):
        qs = [rng.uniform(LOWER, UPPER) for _ in range(3)]
        Js = np.array([iiwa_J(q, m) for q in qs])
        Bs = np.array([DYNAMICS.mass_matrix(q) for q in qs])
        basis = NullSpaceBasis(N, m) if m == 6 else NullSpaceBasis.anchored_at(Js[0])
        Zs = basis(Js)
        Z_sharps, Lambdas = nullspace_inverse_and_inertia(Zs, Bs)
        for i in range(3):
            Z = basis(Js[i])
            tolerance = 0.0 if m == 6 else 1e-14
            np.testing.assert_allclose(Zs[i], Z, rtol=0, atol=tolerance)
            np.testing.assert_allclose(Z_sharps[i], nullspace_inverse(Z, Bs[i]), rtol=1e-14)
            np.testing.assert_allclose(Lambdas[i], Z.T @ Bs[i] @ Z, rtol=1e-14)
        if m == 6:
            np.testing.assert_array_equal(generalized_cross_product(Js)[1],
                                          generalized_cross_product(Js[1]))
            Js[2, -1] = Js[2, 0]  # two equal rows in the last matrix only
            with pytest.raises(np.linalg.LinAlgError, match="lost rank"):
                basis(Js)


@FAST
@given(iiwa_configurations(), velocities())
def test_zCz_is_half_of_z_Bdot_z(q, v):
    """zᵀ C(q, q̇) z = ½ zᵀ Ḃ z for the Christoffel C (Ḃ − 2C is skew), which is what
    nullspace_coriolis uses for r = 1 in place of the polarized C z."""
    J = iiwa_J(q, 6)
    assume(sigma_min(J) > 0.02)
    z = NullSpaceBasis(N, 6)(J)
    B_dot, _ = autodiff_rates(q, v)
    zCz = float(z[:, 0] @ DYNAMICS.coriolis_times(q, v, z[:, 0]))
    scale = max_abs(B_dot) + 1e-3
    assert abs(zCz - 0.5 * float(z[:, 0] @ B_dot @ z[:, 0])) <= 1e-12 * scale
    Lambda = z.T @ DYNAMICS.mass_matrix(q) @ z
    Z_sharp_dot = np.ones((1, N))
    np.testing.assert_allclose(nullspace_coriolis(z, Lambda, Z_sharp_dot, B_dot),
                               nullspace_coriolis(z, Lambda, Z_sharp_dot, B_dot,
                                                  DYNAMICS.coriolis_times(q, v, z)),
                               rtol=0, atol=1e-12 * scale)
    with pytest.raises(ValueError, match="C Z when r > 1"):
        nullspace_coriolis(np.eye(N)[:, :2], np.eye(2), np.ones((2, N)), B_dot)


def test_mass_matrices_and_jacobians_equal_single_calls():
    rng = np.random.default_rng(5)
    points = rng.uniform(LOWER, UPPER, (3, N))
    B, J = DYNAMICS.mass_matrices_and_jacobians(points)
    assert B.shape == (3, N, N) and J.shape == (3, 6, N)
    for i, q in enumerate(points):
        np.testing.assert_array_equal(B[i], DYNAMICS.mass_matrix(q))
        np.testing.assert_array_equal(J[i], DYNAMICS.jacobian(q))


def test_central_difference_points():
    q, v = np.arange(N, dtype=float), np.full(N, 2.0)
    (plus, minus), factor = central_difference_points(q, v, 1e-5)
    unit = v / np.linalg.norm(v)
    np.testing.assert_array_equal(plus, q + 1e-5 * unit)
    np.testing.assert_array_equal(minus, q - 1e-5 * unit)
    assert factor == np.linalg.norm(v) / 2e-5
    assert central_difference_points(q, np.zeros(N)) is None
