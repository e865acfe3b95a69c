"""The compiled kernel (`control.law_kernel`) computes the same law as the numpy one.

`NullSpaceImpedanceLaw` evaluates the common r = 1 step with the kernel and every other
step with numpy; `compiled=False` keeps them all in numpy. In a run the kernel takes the
model's terms from the model's table (`control.rigid_body_kernel`, pinned to the plant by
test_rigid_body_kernel.py); here it takes the plant's, as the numpy law does, so that the
kernel changes only the order of floating-point operations and every output must agree to
1e-9 relative:

(a) along 3 s of the seed benchmark with its collision moved into it (every tick, the
    run's own law with its limits and torque-rate state), for the four estimators;
(b) at 10⁴ random states: q anywhere within the limits (so the joint-limit avoidance acts
    at many of them), q̇ up to the velocity limits, random references, gains, estimator
    states and previous commands, the four estimators, with and without the limits.

Where the kernel declines (σ below the damping threshold, matrix gains), the law takes the
numpy path, so there the two are identical.

`test_law_equivalence.py` pins the compiled law to the frozen reference law as well.
"""

from __future__ import annotations

import dataclasses

import law_fixture_states as fixture
import numpy as np
import pytest

from nsimp_drake.arms.config import default_arm
from nsimp_drake.control.gains import NullSpaceImpedanceGains
from nsimp_drake.control.law import ESTIMATORS, NullSpaceImpedanceLaw
from nsimp_drake.control.limits import ControllerLimitsConfig
from nsimp_drake.control.singularity import SingularityDamping, task_conditioning
from nsimp_drake.experiments.benchmark_recording import LawInput

TOLERANCE = 1e-9
COMPARED = ("tau", "estimator_rate", "gamma", "nu", "e_t", "e_v", "tau_unlimited",
            "limit_activity")
LIMITS = ControllerLimitsConfig().resolve(default_arm().limits, 1e-3)


def numpy_twin(law: NullSpaceImpedanceLaw) -> NullSpaceImpedanceLaw:
    """The same law (model, gains, basis, damping, limits), all in numpy."""
    twin = NullSpaceImpedanceLaw(law.dynamics, NullSpaceImpedanceGains(), law.m, law.estimator,
                                 law.basis, law.derivative_step, law.singularity, law.limits,
                                 compiled=False)
    twin.gains, twin._diagonal = law.gains, law._diagonal
    return twin


def relative_difference(fast, slow) -> float:
    """The largest max |fast − slow| / max(|slow|, 1e-3) over `COMPARED` and σ."""
    worst = abs(fast.sigma - slow.sigma) / max(abs(slow.sigma), 1e-3) if np.isfinite(
        slow.sigma) else float(fast.sigma != slow.sigma)
    for field in COMPARED:
        a, b = getattr(fast, field), getattr(slow, field)
        worst = max(worst, np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-3))
    return worst


def worst_difference(law: NullSpaceImpedanceLaw, inputs: list[LawInput]) -> float:
    """The worst `relative_difference` of the kernel on the plant's terms (the model's table
    off: test_rigid_body_kernel.py pins the table) against the numpy law."""
    twin = numpy_twin(law)
    tree, law._tree = law._tree, None
    try:
        return max(relative_difference(x.evaluate(law), x.evaluate(twin)) for x in inputs)
    finally:
        law._tree = tree


@pytest.fixture(scope="module")
def closed_loop():
    """The run's law and its inputs at every tick of 3 s of the seed benchmark."""
    recording = fixture.seed_benchmark_recording()
    return recording.controller.law, recording.inputs


@pytest.mark.parametrize("entry", ["_tree_kernel", "_kernel"])
def test_the_run_uses_the_kernel(closed_loop, entry):
    """With the model's table the run's every tick is one call of the kernel on it; on a
    model without one (`_tree` None), every tick is the kernel on the plant's terms."""
    law, inputs = closed_loop
    assert law._tree is not None and law.limits is not None
    calls = []
    kernel, tree = getattr(law, entry), law._tree
    setattr(law, entry, lambda *args: calls.append(1) or kernel(*args))
    if entry == "_kernel":
        law._tree = None
    try:
        for x in inputs[:200]:
            x.evaluate(law)
    finally:
        setattr(law, entry, kernel)
        law._tree = tree
    assert np.all(inputs[0].v == 0.0) and len(calls) == 200  # at rest too, none declined


@pytest.mark.parametrize("estimator", ESTIMATORS)
def test_kernel_equals_numpy_along_the_seed_benchmark(closed_loop, estimator):
    law, inputs = closed_loop
    if estimator != law.estimator:
        law = NullSpaceImpedanceLaw(law.dynamics, NullSpaceImpedanceGains(), law.m, estimator,
                                    law.basis, law.derivative_step, law.singularity, law.limits)
        rng = np.random.default_rng(2)
        inputs = [dataclasses.replace(x, tau_ext_measured=rng.normal(0.0, 5.0, law.n))
                  for x in inputs]
    worst = worst_difference(law, inputs)
    print(f"\n{estimator}: worst relative difference along the run {worst:.2e}")
    assert worst <= TOLERANCE


def random_input(rng: np.random.Generator, estimator: str) -> LawInput:
    """A random state within the limits, well conditioned or not, and a previous command."""
    q = rng.uniform(fixture.LOWER, fixture.UPPER)
    v = rng.uniform(-1.0, 1.0, q.size) * fixture.V_LIMIT
    reference, tau_ext = fixture.random_reference(rng, q, estimator)
    K_q, D_q = (rng.uniform(1.0, 100.0, q.size) for _ in range(2))
    tau_previous = rng.normal(0.0, 30.0, q.size) if rng.random() < 0.5 else None
    return LawInput(0.0, q, v, reference, rng.normal(0.0, 50.0, q.size), tau_ext, K_q, D_q,
                    tau_previous)


def test_kernel_equals_numpy_at_random_states():
    """10⁴ states, the four estimators in turn, half with the limits."""
    rng = np.random.default_rng(31)
    laws = {(estimator, limited): NullSpaceImpedanceLaw(
        fixture.DYNAMICS, NullSpaceImpedanceGains(), 6, estimator, singularity=SingularityDamping(),
        limits=LIMITS if limited else None) for estimator in ESTIMATORS for limited in (0, 1)}
    twins = {key: numpy_twin(law) for key, law in laws.items()}
    for law in laws.values():
        law._tree = None  # the kernel on the plant's terms, as worst_difference
    worst, avoided, damped, limited, unlimited = 0.0, 0, 0, 0, 0
    for i in range(10_000):
        key = (ESTIMATORS[i % 4], (i // 4) % 2)
        x = random_input(rng, key[0])
        if rng.random() < 0.5:  # a last command near this one, as in a run
            near = x.evaluate(twins[key]).tau_unlimited + rng.normal(0.0, 0.5, x.q.size)
            x = dataclasses.replace(x, tau_previous=near)
        fast, slow = x.evaluate(laws[key]), x.evaluate(twins[key])
        worst = max(worst, relative_difference(fast, slow))
        avoided += int(fast.limit_activity[2] > 0.0)
        damped += int(slow.damping_sq > 0.0)
        if key[1]:
            acted = bool(np.any(slow.tau != slow.tau_unlimited))
            limited, unlimited = limited + acted, unlimited + (not acted)
    print(f"\nworst relative difference {worst:.2e}; avoidance acted at {avoided}, "
          f"damped at {damped}; a limit on the command acted at {limited}, none at {unlimited}")
    # Every path of the law was exercised: avoidance, damping, and the limits acting or not
    # (random references and speeds are harsh: no limit acts at about 2 % of these states).
    assert avoided > 1000 and damped > 10 and limited > 500 and unlimited > 50
    assert worst <= TOLERANCE


@pytest.mark.parametrize("table", [True, False])
def test_where_the_kernel_declines_the_numpy_law_runs(table):
    """Below the damping threshold the numpy law runs: the same numbers exactly, moving or at
    rest, with the plant evaluated once at the difference's points (by the numpy step with
    the model's table, by the kernel's call without); at rest elsewhere the kernel runs
    (Ż# = Ḃ = 0), to the tolerance."""
    rng = np.random.default_rng(5)
    law = NullSpaceImpedanceLaw(fixture.DYNAMICS, NullSpaceImpedanceGains(), 6, "momentum",
                                singularity=SingularityDamping(), limits=LIMITS)
    if not table:
        law._tree = None
    twin = numpy_twin(law)
    q_stretched = np.array([0.1, 0.3, 0.2, 0.05, 0.1, 0.4, 0.0])  # elbow nearly straight
    J = fixture.DYNAMICS.jacobian(q_stretched)[:6]
    assert task_conditioning(J, np.linalg.inv(fixture.DYNAMICS.mass_matrix(q_stretched))) < 0.1
    model_calls = []
    points_call = fixture.DYNAMICS.mass_matrices_and_jacobians
    for v in (rng.normal(0.0, 0.3, 7), np.zeros(7)):
        reference, _ = fixture.random_reference(rng, q_stretched, "momentum")
        x = LawInput(0.0, q_stretched, v, reference, rng.normal(0.0, 5.0, 7), None, None, None)
        fixture.DYNAMICS.mass_matrices_and_jacobians = (
            lambda points: model_calls.append(1) or points_call(points))
        try:
            fast = x.evaluate(law)
        finally:
            del fixture.DYNAMICS.mass_matrices_and_jacobians
        slow = x.evaluate(twin)
        for field in COMPARED:
            np.testing.assert_array_equal(getattr(fast, field), getattr(slow, field))
    assert len(model_calls) == 1  # moving: one evaluation at the points
    for _ in range(20):
        x = dataclasses.replace(random_input(rng, "momentum"), v=np.zeros(7))
        assert relative_difference(x.evaluate(law), x.evaluate(twin)) <= TOLERANCE


def test_a_wrong_kernel_is_caught():
    """The comparison can fail: a kernel given |v|/h for the difference's factor |v|/(2h)."""
    rng = np.random.default_rng(0)
    law = NullSpaceImpedanceLaw(fixture.DYNAMICS, NullSpaceImpedanceGains(), 6, "momentum")
    law._tree = None
    twin = numpy_twin(law)
    kernel = law._kernel
    law._kernel = lambda *args: kernel(*args[:7], 2.0 * args[7], *args[8:])
    x = random_input(rng, "momentum")
    assert relative_difference(x.evaluate(law), x.evaluate(twin)) > 1e3 * TOLERANCE
