"""The states of `tests/data/law_outputs_before_damping.npz`: the law's outputs as they were
before the singularity-robust law (issue 8), at states where the arm is well conditioned.

`fixture_inputs(m)` rebuilds the same inputs on every run (a seeded generator): q within
the joint limits with σ_min(J B^-1/2) ≥ 0.1 (the damping threshold's default; the test
keeps only the states above the law's actual threshold), q̇ up to the velocity limits, a
random reference, estimator state, measured τ_ext and null-space gains, the four
estimators in turn, and for m = 3 an anchor near the state. `python tests/law_fixture_states.py`
wrote the file at commit 4e48bbc, before the law changed; do not regenerate it from a
later law, it is the yardstick.
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np
from arm_model import DYNAMICS, LOWER, UPPER, V_LIMIT
from pydrake.math import RigidTransform, RollPitchYaw

from nsimp_drake.control.law import ESTIMATORS, TaskReference
from nsimp_drake.control.singularity import task_conditioning
from nsimp_drake.experiments.benchmark_recording import Recording, record_law_inputs
from nsimp_drake.experiments.scenario import load_scenario

FIXTURE = Path(__file__).resolve().parent / "data" / "law_outputs_before_damping.npz"
FIELDS = ("tau", "estimator_rate", "gamma", "nu", "e_t", "e_v")
STATES_PER_TASK = 500
SIGMA_FLOOR = 0.1


@functools.cache
def seed_benchmark_recording() -> Recording:
    """The controller's inputs at every tick of 3 s of the seed benchmark, its collision moved
    to 1.5 s (one simulation, shared by the test modules that replay it)."""
    scenario = load_scenario("diagrams/seed_benchmark.yaml", "{metrics_start_s: 0.5}")
    pulse = dataclasses.replace(scenario.disturbances[0], start_s=1.5)
    # Cut to 3 s after the pulse moved: a pulse after the end is refused, not dropped.
    return record_law_inputs(dataclasses.replace(scenario, disturbances=[pulse], duration_s=3.0))


def random_reference(rng: np.random.Generator, q: np.ndarray, estimator: str
                     ) -> tuple[TaskReference, np.ndarray | None]:
    """A reference near the hand's pose at q (0.3 rad, 5 cm), random twist, acceleration and
    q_d within the limits, and a measured τ_ext [N m] for the estimators that read one."""
    X_WE = DYNAMICS.pose(q)
    X_WEd = RigidTransform(RollPitchYaw(rng.normal(0.0, 0.3, 3)).ToRotationMatrix()
                           @ X_WE.rotation(), X_WE.translation() + rng.normal(0.0, 0.05, 3))
    reference = TaskReference(X_WEd, rng.normal(0.0, 0.5, 6), rng.normal(0.0, 2.0, 6),
                              rng.uniform(LOWER, UPPER))
    tau_ext = rng.normal(0.0, 10.0, q.size) if estimator in ("measured", "literal") else None
    return reference, tau_ext


def fixture_inputs(m: int):
    """[(estimator, q, v, reference, estimator_state, tau_ext, K_q, D_q, J_anchor or None)]."""
    rng = np.random.default_rng(800 + m)
    inputs = []
    for i in range(STATES_PER_TASK):
        estimator = ESTIMATORS[i % len(ESTIMATORS)]
        while True:
            q = rng.uniform(LOWER, UPPER)
            J = DYNAMICS.jacobian(q)[:m]
            if task_conditioning(J, np.linalg.inv(DYNAMICS.mass_matrix(q))) >= SIGMA_FLOOR:
                break
        v = rng.uniform(-1.0, 1.0, q.size) * V_LIMIT
        reference, tau_ext = random_reference(rng, q, estimator)
        K_q, D_q = rng.uniform(1.0, 100.0, q.size), rng.uniform(1.0, 100.0, q.size)
        J_anchor = None
        if m == 3:
            J_anchor = DYNAMICS.jacobian(np.clip(q + rng.uniform(-0.3, 0.3, q.size),
                                                 LOWER, UPPER))[:m]
        inputs.append((estimator, q, v, reference, rng.normal(0.0, 50.0, q.size), tau_ext,
                       K_q, D_q, J_anchor))
    return inputs


def evaluate_all(make_law, m: int) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Each field of `FIELDS` stacked over the inputs (NaN rows where the law refused), and
    which states were refused. `make_law(estimator, m, J_anchor)` builds the law."""
    results = {field: [] for field in FIELDS}
    refused = []
    for estimator, q, v, reference, s, tau_ext, K_q, D_q, J_anchor in fixture_inputs(m):
        law = make_law(estimator, m, J_anchor)
        try:
            step = law.evaluate(q, v, reference, s, tau_ext, K_q=K_q, D_q=D_q)
        except np.linalg.LinAlgError:  # an anchor too far from the state (m = 3)
            refused.append(True)
            for field in FIELDS:
                results[field].append(np.full(len(results[field][-1]) if results[field] else 0,
                                              np.nan))
            continue
        refused.append(False)
        for field in FIELDS:
            results[field].append(np.asarray(getattr(step, field), float))
    width = {field: max(len(x) for x in rows) for field, rows in results.items()}
    stacked = {field: np.array([x if len(x) else np.full(width[field], np.nan) for x in rows])
               for field, rows in results.items()}
    return stacked, np.array(refused)


def _make_law_as_it_was(estimator: str, m: int, J_anchor):
    from nsimp_drake.control.gains import NullSpaceImpedanceGains
    from nsimp_drake.control.law import NullSpaceImpedanceLaw
    from nsimp_drake.control.nullspace import NullSpaceBasis

    basis = None if J_anchor is None else NullSpaceBasis.anchored_at(J_anchor)
    return NullSpaceImpedanceLaw(DYNAMICS, NullSpaceImpedanceGains(), m, estimator, basis)


if __name__ == "__main__":
    arrays = {}
    for m in (6, 3):
        stacked, refused = evaluate_all(_make_law_as_it_was, m)
        arrays.update({f"m{m}_{field}": value for field, value in stacked.items()})
        arrays[f"m{m}_refused"] = refused
    np.savez_compressed(FIXTURE, **arrays)
    print(f"wrote {FIXTURE}")
