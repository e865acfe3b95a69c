"""The law near singular configurations (`control.singularity`, `NullSpaceBasis.damped`).

- Away from singularities (σ_min(J B^-1/2) ≥ the threshold) the law is the one before the
  damping existed, to 1e-12 (its outputs at 1000 states were recorded then:
  `law_fixture_states.py`).
- Near them, at 10⁴ Hypothesis states that include states within 1e-8 rad of each singular
  family of the iiwa (elbow straight q4 = 0; q = 0, the arm straight up; fully stretched,
  q4 = q6 = 0), nothing raises or gives a NaN, the command stays within the effort limits,
  and for task errors up to 1 cm (and 0.01 rad) and joint speeds up to 0.1 rad/s the torque
  before saturation stays under TORQUE_BOUND_NM = 400 N m on every joint (observed: 290 N m,
  the same as away from singularities, where the article's D_o = 300 on a 0.7 rad/s hand
  rotation sets it; the undamped law gives 1.2e3 N m at q4 = 1e-3 and 1e7 N m at 1e-8).
- The damped Ż# is the central difference of one smooth function, also where the step
  lands on a singular configuration, checked against Richardson extrapolation.
- The damped basis turns continuously through a singularity, and so does the torque.
"""

from __future__ import annotations

import numpy as np
import pytest
from arm_model import DYNAMICS, LOWER, UPPER
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from law_fixture_states import FIELDS, FIXTURE, evaluate_all, fixture_inputs
from pydrake.math import RigidTransform, RollPitchYaw
from worst_observed import WorstObserved

from nsimp_drake.arms.config import default_arm
from nsimp_drake.control.gains import NullSpaceImpedanceGains
from nsimp_drake.control.law import NullSpaceImpedanceLaw, TaskReference
from nsimp_drake.control.limits import ControllerLimitsConfig
from nsimp_drake.control.nullspace import NullSpaceBasis, nullspace_inverse
from nsimp_drake.control.singularity import (
    SingularityDamping,
    damping_squared,
    lost_motion_damping_torque,
    task_conditioning,
)

N = 7
Q0 = np.array([0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0])
DAMPING = SingularityDamping()
LIMITS = ControllerLimitsConfig().resolve(default_arm().limits, 1e-3)
TORQUE_BOUND_NM = 400.0
REPORT = WorstObserved("worst observed:", 60, ".4g")
print_report = REPORT.printing_fixture()
record = REPORT.largest


def damped_law(m: int, basis: NullSpaceBasis, limits=LIMITS) -> NullSpaceImpedanceLaw:
    return NullSpaceImpedanceLaw(DYNAMICS, NullSpaceImpedanceGains(), m, "momentum", basis,
                                 singularity=DAMPING, limits=limits)


def sigma_at(q: np.ndarray, m: int) -> float:
    return float(task_conditioning(DYNAMICS.jacobian(q)[:m], np.linalg.inv(DYNAMICS.mass_matrix(q))))


# ----------------------------------------------------------- above the threshold: unchanged


@pytest.mark.parametrize("m", [6, 3])
def test_law_equals_the_law_before_damping_above_the_threshold(m):
    """At the recorded states with σ ≥ the threshold, the damped law (with the default damping)
    gives what the law gave before it existed, to 1e-12 of each field's scale.

    The numpy law, whose arithmetic is the recorded one's; the compiled kernel rounds in
    another order, and test_law_kernel.py pins it to the numpy law to 1e-9."""
    recorded = np.load(FIXTURE)

    def make_law(estimator, m, J_anchor):
        basis = None if J_anchor is None else NullSpaceBasis.anchored_at(J_anchor)
        return NullSpaceImpedanceLaw(DYNAMICS, NullSpaceImpedanceGains(), m, estimator, basis,
                                     singularity=DAMPING, compiled=False)

    found, refused = evaluate_all(make_law, m)
    np.testing.assert_array_equal(refused, recorded[f"m{m}_refused"])
    above = np.array([sigma_at(x[1], m) >= DAMPING.threshold for x in fixture_inputs(m)])
    kept = above & ~refused
    assert kept.sum() >= 450  # the fixture's states were drawn above 0.1, the default
    for field in FIELDS:
        new, old = found[field][kept], recorded[f"m{m}_{field}"][kept]
        # Relative to the field's largest entry (1 where it is 0, as for the rate of `off`).
        scale = np.max(np.abs(old), axis=1, keepdims=True)
        scale = np.where(scale > 0.0, scale, 1.0)
        if field == "nu":
            scale = np.maximum(scale, 1e-3)
        worst = float(np.max(np.abs(new - old) / scale))
        record(f"above threshold, m = {m}: {field} relative difference", worst)
        assert worst <= 1e-12, (field, worst)


def test_damping_schedule_is_zero_above_the_threshold_smooth_and_full_at_zero():
    sigma = np.linspace(0.0, 2.0 * DAMPING.threshold, 4001)
    lam2 = damping_squared(sigma, DAMPING)
    assert lam2[0] == DAMPING.max_damping**2
    assert np.all(lam2[sigma >= DAMPING.threshold] == 0.0)
    assert np.all(np.diff(lam2) <= 0.0)  # monotone
    # C¹ (indeed C^∞): the slope tends to 0 at the threshold from below, no kink.
    slope = np.diff(lam2) / np.diff(sigma)
    near = (sigma[1:] > 0.99 * DAMPING.threshold) & (sigma[1:] <= DAMPING.threshold)
    assert np.max(np.abs(slope[near])) < 1e-12 * DAMPING.max_damping**2 / DAMPING.threshold
    assert np.max(np.abs(slope)) > 1.0 * DAMPING.max_damping**2 / DAMPING.threshold  # it acts
    assert damping_squared(0.5 * DAMPING.threshold, SingularityDamping(threshold=0.0)) == 0.0


# ------------------------------------------------------------ near the singular families

FAMILIES = ("elbow straight", "straight up", "fully stretched", "anywhere")


@st.composite
def near_singular_states(draw):
    """(family, q, q̇, error, rotation): q within 1e-8 rad of a singular family (or anywhere in
    the limits), |q̇_i| ≤ 0.1 rad/s, a position error ≤ 1 cm and a rotation ≤ 0.01 rad."""
    family = draw(st.sampled_from(FAMILIES))
    q = np.array([draw(st.floats(float(lo), float(hi))) for lo, hi in zip(LOWER, UPPER)])
    tiny = st.floats(-1e-8, 1e-8)
    if family == "elbow straight":
        q[3] = draw(tiny)
    elif family == "straight up":
        q = np.array([draw(tiny) for _ in range(N)])
    elif family == "fully stretched":
        q[3], q[5] = draw(tiny), draw(tiny)
    v = np.array([draw(st.floats(-0.1, 0.1)) for _ in range(N)])
    def bounded(size):  # a vector of norm ≤ size
        direction = np.array([draw(st.floats(-1.0, 1.0)) for _ in range(3)])
        return size * draw(st.floats(0.0, 1.0)) * direction / max(np.linalg.norm(direction), 1.0)

    return family, q, v, bounded(0.01), bounded(0.01)


def check_near_singular(m: int, state) -> None:
    family, q, v, error, rotation = state
    # m = 6 anchors the damped basis at the default start posture, as a run does; m = 3
    # (anchored basis, r = 4) at the state itself, so that the anchor is never too far.
    basis = NullSpaceBasis.anchored_at(DYNAMICS.jacobian(Q0 if m == 6 else q)[:m])
    law = damped_law(m, basis)
    X_WE = DYNAMICS.pose(q)
    X_WEd = RigidTransform(RollPitchYaw(rotation).ToRotationMatrix() @ X_WE.rotation(),
                           X_WE.translation() + error)
    reference = TaskReference(X_WEd, np.zeros(6), np.zeros(6), q.copy())
    step = law.evaluate(q, v, reference, law.initial_estimator_state(q, v))
    assert np.all(np.isfinite(step.tau)) and np.all(np.isfinite(step.estimator_rate))
    assert np.all(np.abs(step.tau) <= LIMITS.effort)  # the command, after saturation
    worst = float(np.max(np.abs(step.tau_unlimited)))
    record(f"|τ| before saturation [N m], m = {m}, {family}", worst)
    assert worst <= TORQUE_BOUND_NM, (family, q, v, worst)


def near(examples: int) -> settings:
    return settings(max_examples=examples, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


@near(8000)
@given(near_singular_states())
def test_pose_task_near_singularities_is_finite_and_bounded(state):
    check_near_singular(6, state)


@near(2000)
@given(near_singular_states())
def test_position_task_near_singularities_is_finite_and_bounded(state):
    check_near_singular(3, state)


def test_the_undamped_law_breaks_the_bound_there():
    """The bound can fail: without damping the same 1 mm error at q4 = 1e-6 asks for ~1e4 N m."""
    q = Q0.copy()
    q[3] = 1e-6
    X_WE = DYNAMICS.pose(q)
    reference = TaskReference(RigidTransform(X_WE.rotation(), X_WE.translation() + [1e-3, 0, 0]),
                              np.zeros(6), np.zeros(6), q.copy())
    basis = NullSpaceBasis.anchored_at(DYNAMICS.jacobian(Q0)[:6])
    undamped = NullSpaceImpedanceLaw(DYNAMICS, NullSpaceImpedanceGains(), 6, "momentum", basis)
    v = np.zeros(N)
    tau = undamped.evaluate(q, v, reference, undamped.initial_estimator_state(q, v)).tau
    assert np.max(np.abs(tau)) > 10 * TORQUE_BOUND_NM
    damped = damped_law(6, basis, limits=None)
    assert np.max(np.abs(damped.evaluate(q, v, reference, np.zeros(N)).tau)) < TORQUE_BOUND_NM


# ------------------------------------------------------------------ Ż# near singularities


def richardson(function, q, v, h0=2e-3, levels=5):
    """The last diagonal entry of the Richardson tableau of central differences along v."""
    speed = np.linalg.norm(v)
    u = v / speed
    rows = []
    for k in range(levels):
        h = h0 / 2**k
        row = [(function(q + h * u) - function(q - h * u)) * speed / (2 * h)]
        for j in range(1, k + 1):
            row.append(row[j - 1] + (row[j - 1] - rows[k - 1][j - 1]) / (4**j - 1))
        rows.append(row)
    return rows[-1][-1]


def damped_Z_sharp(law: NullSpaceImpedanceLaw, q: np.ndarray):
    """x ↦ Z#(x) of the damped basis anchored and signed as at q: the function the law
    differentiates at q."""
    J_q = DYNAMICS.jacobian(q)[: law.m]
    lam_q = float(law.conditioning(J_q, np.linalg.inv(DYNAMICS.mass_matrix(q)))[1])

    def function(x):
        J_x, B_x = DYNAMICS.jacobian(x)[: law.m], DYNAMICS.mass_matrix(x)
        lam_x = float(law.conditioning(J_x, np.linalg.inv(B_x))[1])
        Z = law.basis.damped(np.stack((J_q, J_x)), np.array([lam_q, lam_x]))[1]
        return nullspace_inverse(Z, B_x)

    return function


@near(60)
@given(st.sampled_from([6, 3]), near_singular_states(),
       st.lists(st.floats(-2.0, 2.0), min_size=N, max_size=N))
# Found with --hypothesis-profile=explore before the damping: the undamped Ż# missed its
# tolerance there (4.96e-8 against 3.57e-8); σ_min(J B^-1/2) = 0.022 is now in the damped region.
@example(3, ("anywhere", np.array([0.0, 0.0, 1.5, 2.0, 0.0, 0.0, 0.0]), np.zeros(N),
             np.zeros(3), np.zeros(3)), list(np.eye(N)[1]))
# A state 1e-5 rad from q = 0 whose central-difference step lands exactly on q = 0 (it raised
# LinAlgError before the damped basis).
@example(6, ("straight up", 1e-5 * np.ones(N) / np.sqrt(N), np.zeros(N), np.zeros(3),
             np.zeros(3)), list(-np.ones(N)))
def test_damped_Z_sharp_rate_is_the_derivative_of_one_smooth_function(m, state, v):
    """Ż# against Richardson extrapolation (order 10) of the same function, 2e-7 of its scale
    (observed ≤ 7.5e-8; the undamped law's tolerance at σ_min(J) = 0.02 is 6e-8)."""
    _, q, _, _, _ = state
    v = np.asarray(v)
    if np.linalg.norm(v) < 1e-3:
        v = np.eye(N)[1]
    anchor = NullSpaceBasis.anchored_at(DYNAMICS.jacobian(np.clip(q + 0.1, LOWER, UPPER))[:m])
    law = damped_law(m, anchor, limits=None)
    J, B = DYNAMICS.jacobian(q)[:m], DYNAMICS.mass_matrix(q)
    if float(law.conditioning(J, np.linalg.inv(B))[1]) == 0.0:
        return  # above the threshold: test_nullspace.py compares with the analytic rate
    try:
        terms = law.null_space_terms(q, v)
    except np.linalg.LinAlgError:  # r > 1 only: the anchor too far, as documented
        assert m == 3
        return
    function = damped_Z_sharp(law, q)
    reference = richardson(function, q, v)
    scale = max(np.max(np.abs(reference)), np.max(np.abs(function(q))) * np.linalg.norm(v))
    error = float(np.max(np.abs(terms.Z_sharp_dot - reference)) / scale)
    record(f"damped Ż# against Richardson, m = {m}", error)
    assert error <= 2e-7


# -------------------------------------------------------------- continuity and dissipation


@pytest.mark.parametrize("through", ["elbow straight", "straight up"])
def test_basis_line_and_torque_are_continuous_through_a_singularity(through):
    """Along a motion that crosses q4 = 0 (or passes through q = 0), 2001 samples: the damped
    basis never vanishes, its line turns by small steps (|cos| between neighbours > 0.999),
    and the law's torque changes by less than 1 N m between neighbours."""
    start = Q0.copy()
    if through == "elbow straight":
        path = [start + s * np.eye(N)[3] * 1.4 for s in np.linspace(0.9, 1.1, 2001)]
    else:
        path = [s * np.array([0.3, 0.2, -0.2, 0.3, 0.1, -0.2, 0.1]) for s in np.linspace(-0.1, 0.1, 2001)]
    basis = NullSpaceBasis.anchored_at(DYNAMICS.jacobian(Q0)[:6])
    law = damped_law(6, basis, limits=None)
    Zs, taus, sigmas = [], [], []
    for q in path:
        X_WE = DYNAMICS.pose(q)
        reference = TaskReference(RigidTransform(X_WE.rotation(), X_WE.translation() + 1e-3),
                                  np.zeros(6), np.zeros(6), q.copy())
        terms = law.null_space_terms(q, np.zeros(N))
        Zs.append(terms.Z[:, 0])
        step = law.evaluate(q, np.zeros(N), reference, np.zeros(N))
        taus.append(step.tau)
        sigmas.append(step.sigma)
    Zs, taus = np.array(Zs), np.array(taus)
    assert min(sigmas) < 1e-4  # it did pass through the singularity
    assert np.all(np.abs(np.linalg.norm(Zs, axis=1) - 1.0) < 1e-12)
    cosines = np.abs(np.sum(Zs[1:] * Zs[:-1], axis=1))
    record(f"continuity through {through}: 1 − min |cos| of neighbouring bases", 1 - cosines.min())
    assert cosines.min() > 0.999
    jumps = np.max(np.abs(np.diff(taus, axis=0)))
    record(f"continuity through {through}: largest torque step [N m]", jumps)
    assert jumps < 1.0


def test_lost_motion_damping_only_removes_energy_and_spares_the_null_space():
    """τ_lost = −d L G Lᵀ q̇ (control.singularity): q̇ᵀ τ_lost ≤ 0, Zᵀ τ_lost = 0, every mode decays
    at a rate of at most d (the eigenvalues of G are in [0, 1]), and it vanishes above the
    threshold, at 300 states with the elbow within 0.3 rad of straight."""
    rng = np.random.default_rng(8)
    basis = NullSpaceBasis.anchored_at(DYNAMICS.jacobian(Q0)[:6])
    law = damped_law(6, basis, limits=None)
    rate = DAMPING.lost_motion_damping
    damped = 0
    for _ in range(300):
        q = rng.uniform(LOWER, UPPER)
        q[3] = rng.uniform(-0.3, 0.3)
        v = rng.uniform(-1.0, 1.0, N)
        J, B = DYNAMICS.jacobian(q)[:6], DYNAMICS.mass_matrix(q)
        lam2 = float(law.conditioning(J, np.linalg.inv(B))[1])
        Z = law.null_space_terms(q, np.zeros(N)).Z
        tau = lost_motion_damping_torque(J, B, Z, lam2, rate, v)
        scale = rate * np.linalg.norm(B, 2) * np.linalg.norm(v)
        if lam2 == 0.0:
            assert np.max(np.abs(tau)) < 1e-9 * scale
            continue
        damped += 1
        assert v @ tau <= 1e-12 * scale * np.linalg.norm(v)
        assert np.max(np.abs(Z.T @ tau)) < 1e-10 * scale
        # The decay rates: ẇ = −d G w in w = Lᵀ q̇, so G = −L⁻¹ τ(q̇ = L⁻ᵀ w) / d.
        L = np.linalg.cholesky(B)
        G = np.column_stack([-np.linalg.solve(L, lost_motion_damping_torque(
            J, B, Z, lam2, rate, np.linalg.solve(L.T, w))) / rate for w in np.eye(N)])
        eigenvalues = np.linalg.eigvalsh(0.5 * (G + G.T))
        record("lost-motion damping: largest eigenvalue of G", eigenvalues[-1])
        assert -1e-9 <= eigenvalues[0] and eigenvalues[-1] <= 1.0 + 1e-9
        assert np.max(np.abs(G - G.T)) < 1e-9
    assert damped >= 100


def test_singular_path_lags_and_catches_up(diagrams_dir):
    """diagrams/singular_path.yaml, to the elbow-straight reach limit and back: no NaN, no trip,
    the command within the effort limits (without saturating), the hand error under 1 cm
    (observed 8.4 mm, as it leaves the limit), and back to 0.5 mm or less within 0.5 s after
    the path leaves the damped region (at 6.21 s; observed from 6.46 s on)."""
    from nsimp_drake.experiments.scenario import load_scenario
    from nsimp_drake.experiments.simulation import simulate

    scenario = load_scenario(diagrams_dir / "singular_path.yaml")
    log, _ = simulate(scenario)
    assert log.status.completed and log.t[-1] == pytest.approx(10.0)
    assert np.all(np.isfinite(log.q)) and np.all(np.isfinite(log.tau))
    assert np.max(np.abs(log.tau) / log.effort_limits) < 0.5
    assert not np.any(log.limit_activity[:, 0] > 0.0)  # never saturated
    error = log.position_error_norm()
    record("singular path: largest hand error [mm]", 1e3 * error.max())
    assert error.max() < 0.01
    assert np.max(error[log.t >= 6.71]) <= 0.5e-3
    sigma = [sigma_at(q, 6) for q in log.q[::50]]
    assert min(sigma) < 0.03  # it did go deep into the damped region
