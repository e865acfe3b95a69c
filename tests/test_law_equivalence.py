"""The fast `NullSpaceImpedanceLaw` computes the same law as the frozen one in `reference_law.py`.

The speed-up of issue 10 (one model call for both points of the central difference, the
basis and Z# at all three points as one batched computation, B⁻¹ computed once, diagonal
gains as vectors, zᵀ C z = ½ zᵀ Ḃ z for r = 1, C Z with the positions set once) changes no
formula, only the order of floating-point operations. So the torque and the estimator rate
(and γ, ν, the task errors) must agree with the reference to 1e-9 relative:

(a) along a closed-loop run of the seed benchmark, shortened to 3 s with its collision
    moved into it, at every control tick, for all four estimators on the same states;
(b) at 10⁴ random states: q within the joint limits and σ_min(J) ≥ 0.02, q̇ up to the
    iiwa's velocity limits, random references, estimator states, measured τ_ext and null-space
    gains, for every estimator, r = 1 (m = 6) and r = 4 (m = 3, anchored basis).

Since issue 8 the law has a damped form near singularities and limits on its command; the
reference is the undamped law without limits. So (a) compares the run's states with the
run's law stripped of its limits (the run stays above the damping threshold: σ_min(J B^-1/2)
≥ 0.18), and (b) also asks σ_min(J B^-1/2) ≥ the damping threshold (0.1), where the
damped law is the undamped one (`test_singularity_robust_law.py` pins that to 1e-12).

A wrong term (a lost factor ½, a transposed Z#, a stale B⁻¹, a one-sided difference) moves
these by 1e-6 or more.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from law_fixture_states import (
    DYNAMICS,
    LOWER,
    UPPER,
    V_LIMIT,
    random_reference,
    seed_benchmark_recording,
)
from reference_law import ReferenceLaw

from nsimp_drake.control.gains import NullSpaceImpedanceGains
from nsimp_drake.control.law import ESTIMATORS, NullSpaceImpedanceLaw
from nsimp_drake.control.nullspace import NullSpaceBasis
from nsimp_drake.control.singularity import SingularityDamping, task_conditioning
from nsimp_drake.experiments.benchmark_recording import LawInput

TOLERANCE = 1e-9
COMPARED = ("tau", "estimator_rate", "gamma", "nu", "e_t", "e_v")


def relative_difference(fast, reference, v: np.ndarray) -> dict[str, float]:
    """max |fast − reference| / scale per compared field of two ControlSteps.

    The scale is the reference's largest entry; for ν, which vanishes when the arm moves
    only in the task space, at least 1e-3 |q̇| (ν has units of q̇).
    """
    differences = {}
    for field in COMPARED:
        a, b = getattr(fast, field), getattr(reference, field)
        scale = np.max(np.abs(b), initial=0.0)
        if field == "nu":
            scale = max(scale, 1e-3 * float(np.linalg.norm(v)))
        error = np.max(np.abs(a - b), initial=0.0)
        differences[field] = error / scale if scale > 0 else error
    return differences


def worst_difference(law: NullSpaceImpedanceLaw, inputs: list[LawInput]) -> dict[str, float]:
    reference = ReferenceLaw(law)
    worst = dict.fromkeys(COMPARED, 0.0)
    for x in inputs:
        found = relative_difference(x.evaluate(law), x.evaluate(reference), x.v)
        worst = {field: max(worst[field], found[field]) for field in COMPARED}
    return worst


def with_estimator(law: NullSpaceImpedanceLaw, estimator: str) -> NullSpaceImpedanceLaw:
    """The same law on the same model and basis, with this estimator, the default singularity
    damping and no limits."""
    return NullSpaceImpedanceLaw(law.dynamics, NullSpaceImpedanceGains(), law.m, estimator,
                                 law.basis, law.derivative_step, singularity=SingularityDamping())


@pytest.fixture(scope="module")
def closed_loop_inputs():
    """The controller's inputs at every tick of 3 s of the seed benchmark, collision at 1.5 s."""
    recording = seed_benchmark_recording()
    law = recording.controller.law
    assert law.limits is not None  # the run's law enforced them
    inputs = [dataclasses.replace(x, tau_previous=None) for x in recording.inputs]
    return inputs, with_estimator(law, law.estimator)


def test_closed_loop_run_covers_motion_and_the_collision(closed_loop_inputs):
    """The recorded states are those of a real run: the target and the arm move, and it is hit."""
    inputs, law = closed_loop_inputs
    assert len(inputs) == 3001
    speeds = np.array([np.linalg.norm(x.v) for x in inputs])
    assert speeds[0] == 0.0 and speeds.max() > 0.3
    p_d = np.array([x.reference.X_WEd.translation() for x in inputs])
    assert np.linalg.norm(p_d[-1] - p_d[0]) > 0.05  # each tick kept its own target
    gamma = np.array([x.evaluate(law).gamma for x in inputs[1400:1700:10]])
    assert np.abs(gamma).max() > 5.0  # the estimator sees the 50 N hit on link 4


@pytest.mark.parametrize("estimator", ESTIMATORS)
def test_fast_law_equals_reference_along_the_seed_benchmark(closed_loop_inputs, estimator):
    inputs, law = closed_loop_inputs
    assert min(x.evaluate(law).sigma for x in inputs[::50]) >= 0.18  # never damped
    if estimator != law.estimator:
        law = with_estimator(law, estimator)
        rng = np.random.default_rng(1)
        inputs = [dataclasses.replace(x, tau_ext_measured=rng.normal(0.0, 5.0, law.n))
                  for x in inputs]
    worst = worst_difference(law, inputs)
    print(f"\n{estimator}: worst relative difference along the run {worst}")
    assert max(worst.values()) <= TOLERANCE, worst


def sigma_min(J: np.ndarray) -> float:
    return float(np.linalg.svd(J, compute_uv=False)[-1])


def random_input(rng: np.random.Generator, m: int, estimator: str) -> LawInput:
    """A state away from singularities of J, a random reference, gains and estimator state.

    Away means σ_min(J) ≥ 0.02 and σ_min(J B^-1/2) ≥ the damping threshold.
    """
    threshold = SingularityDamping().threshold
    while True:
        q = rng.uniform(LOWER, UPPER)
        J = DYNAMICS.jacobian(q)[:m]
        if (sigma_min(J) >= 0.02
                and task_conditioning(J, np.linalg.inv(DYNAMICS.mass_matrix(q))) >= threshold):
            break
    v = rng.uniform(-1.0, 1.0, q.size) * V_LIMIT
    reference, tau_ext = random_reference(rng, q, estimator)
    gains = [rng.uniform(1.0, 100.0, q.size) for _ in range(2)] if rng.random() < 0.5 else None
    K_q, D_q = (None, None) if gains is None else gains
    return LawInput(0.0, q, v, reference, rng.normal(0.0, 50.0, q.size), tau_ext, K_q, D_q)


@pytest.mark.parametrize("m", [6, 3])
def test_fast_law_equals_reference_at_random_states(m):
    """5000 states per task size (10⁴ in all), the four estimators in turn."""
    rng = np.random.default_rng(10 + m)
    laws = {estimator: NullSpaceImpedanceLaw(DYNAMICS, NullSpaceImpedanceGains(), 6, estimator,
                                             singularity=SingularityDamping())
            for estimator in ESTIMATORS}
    worst = dict.fromkeys(COMPARED, 0.0)
    refused = 0
    for i in range(5000):
        estimator = ESTIMATORS[i % len(ESTIMATORS)]
        x = random_input(rng, m, estimator)
        if m == 6:
            law = laws[estimator]
        else:  # an anchor near the state, as a run anchors at its start posture
            J_anchor = DYNAMICS.jacobian(np.clip(x.q + rng.uniform(-0.3, 0.3, x.q.size),
                                                 LOWER, UPPER))[:m]
            law = NullSpaceImpedanceLaw(DYNAMICS, NullSpaceImpedanceGains(), m, estimator,
                                        NullSpaceBasis.anchored_at(J_anchor),
                                        singularity=SingularityDamping())
        reference = ReferenceLaw(law)
        try:
            expected = x.evaluate(reference)
        except np.linalg.LinAlgError:  # the anchor is too far: both must refuse the state
            with pytest.raises(np.linalg.LinAlgError):
                x.evaluate(law)
            refused += 1
            continue
        found = relative_difference(x.evaluate(law), expected, x.v)
        worst = {field: max(worst[field], found[field]) for field in COMPARED}
    print(f"\nm = {m}: worst relative difference at random states {worst}; refused {refused}")
    assert refused < 250
    assert max(worst.values()) <= TOLERANCE, worst


def test_a_wrong_term_is_caught():
    """The comparison can fail: a doubled Ḃ (what a lost ½ in zᵀ C z = ½ zᵀ Ḃ z does to μ_ν),
    in the numpy law (test_law_kernel.py mutates the compiled kernel)."""
    rng = np.random.default_rng(0)
    law = NullSpaceImpedanceLaw(DYNAMICS, NullSpaceImpedanceGains(), 6, "momentum",
                                compiled=False)
    reference = ReferenceLaw(law)
    x = random_input(rng, 6, "momentum")
    null = law.null_space_terms
    law.null_space_terms = lambda *a: dataclasses.replace(null(*a), B_dot=2.0 * null(*a).B_dot)
    found = relative_difference(x.evaluate(law), x.evaluate(reference), x.v)
    assert found["tau"] > 1e3 * TOLERANCE and found["estimator_rate"] > 1e3 * TOLERANCE
