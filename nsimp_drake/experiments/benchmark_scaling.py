"""How the law's tick grows with the number of joints n, on synthetic serial chains.

For each n, a chain of `arms.serial_chain` with the default gains and a full-pose task
(m = 6, so r = n − 6 and, for n > 7, the anchored basis and C Z from 2r bias terms), at
random states near a well-conditioned configuration q0: q = q0 + 0.05 rad noise,
q̇ of 0.3 rad/s noise, a desired pose near X_WE(q0), a small desired twist and
acceleration, a random estimator state. `NullSpaceImpedanceLaw.evaluate` is timed on
them as in `benchmark.tick_benchmark` (each round over every chain in turn); the
exponent b of median ∝ n^b is the least-squares slope of log median against log n.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform

from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.arms.serial_chain import make_serial_chain_plant
from nsimp_drake.control.gains import NullSpaceImpedanceGains
from nsimp_drake.control.law import NullSpaceImpedanceLaw, TaskReference
from nsimp_drake.control.nullspace import NullSpaceBasis
from nsimp_drake.experiments.benchmark import CLOCKS, percentiles, time_kinds
from nsimp_drake.experiments.benchmark_recording import LawInput
from nsimp_drake.experiments.benchmark_ticks import law_timer

__all__ = ["SCALING_JOINTS", "chain_law_inputs", "scaling_benchmark"]

SCALING_JOINTS = (7, 10, 14, 20)


def chain_law_inputs(n: int, states: int, seed: int = 0
                     ) -> tuple[NullSpaceImpedanceLaw, list[LawInput]]:
    """The law on an n-joint chain, and `states` random inputs for it (module docstring)."""
    plant, frame_E = make_serial_chain_plant(n)
    dynamics = ArmDynamics(plant, frame_E)
    rng = np.random.default_rng(seed)
    # The best-conditioned of a few random configurations: every state stays far from rank loss.
    candidates = rng.uniform(-1.0, 1.0, (20, n))
    q0 = max(candidates, key=lambda q: np.linalg.svd(dynamics.jacobian(q), compute_uv=False)[-1])
    basis = NullSpaceBasis.anchored_at(dynamics.jacobian(q0))
    law = NullSpaceImpedanceLaw(dynamics, NullSpaceImpedanceGains(), 6, "momentum", basis)
    X_WE0 = dynamics.pose(q0)
    inputs = []
    for _ in range(states):
        reference = TaskReference(
            RigidTransform(X_WE0.rotation(), X_WE0.translation() + 0.01 * rng.normal(size=3)),
            0.1 * rng.normal(size=6), 0.5 * rng.normal(size=6), q0)
        inputs.append(LawInput(0.0, q0 + 0.05 * rng.normal(size=n), 0.3 * rng.normal(size=n),
                               reference, rng.normal(size=n), None, None, None))
    return law, inputs


def scaling_benchmark(joints=SCALING_JOINTS, states: int = 200, rounds: int = 3,
                      clock: str = "cpu") -> dict:
    """`scaling`: [{n, median_us, p90_us, p99_us}] of the law's tick, `scaling_exponent` over
    all of them and `scaling_exponent_r_above_1` over the chains with n > 7.

    Each round times every chain in turn, so that a burst of load elsewhere hits all alike.
    """
    laws = {n: chain_law_inputs(n, states) for n in joints}
    timers = {n: law_timer(law, inputs) for n, (law, inputs) in laws.items()}
    samples = time_kinds(timers, rounds, CLOCKS[clock])
    rows = []
    for n in joints:
        figures = percentiles(samples[n])
        rows.append({"n": n, "median_us": figures["median"], "p90_us": figures["p90"],
                     "p99_us": figures["p99"]})
    # r = 1 (n = 7) takes the cross product and ½ zᵀ Ḃ z, r > 1 the anchored basis and C Z:
    # the slope over the chains with r > 1 alone is the growth of one algorithm.
    above = [row for row in rows if row["n"] > 7]
    return {"scaling": rows, "scaling_exponent": _slope(rows),
            "scaling_exponent_r_above_1": _slope(above) if len(above) > 1 else None,
            "scaling_method": {"states": states, "rounds": rounds, "clock": clock, "m": 6}}


def _slope(rows: list[dict]) -> float:
    """The least-squares slope of log median_us against log n."""
    return float(np.polyfit(np.log([row["n"] for row in rows]),
                            np.log([row["median_us"] for row in rows]), 1)[0])

