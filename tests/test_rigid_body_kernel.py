"""The compiled model (`control.rigid_body_kernel` on `arms.tree_table`) is the plant's.

In a run the law's kernel takes B, C q̇, g, J, J̇ q̇ and X_WE from the model's table, not from
the MultibodyPlant. So the table's terms must be the plant's to rounding: 1e-12 relative
at random states (measured: below 4e-15), for both arms, with a payload and E off the
flange, and for synthetic chains of 7 and 20 joints. A wrong table (a mass off by 1 %, an
axis reversed) misses that by orders of magnitude, and `ArmDynamics.tree` refuses it.

The whole law on the table is pinned to the frozen reference law (which reads the plant)
by test_law_equivalence.py, along the seed benchmark and at 10⁴ random states.
"""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PrismaticJoint,
    RevoluteJoint,
    SpatialInertia,
)

from nsimp_drake.arms.config import ArmPreset, load_arm
from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.arms.model_file import make_arm_model_plant
from nsimp_drake.arms.payload import PayloadConfig
from nsimp_drake.arms.serial_chain import make_serial_chain_plant
from nsimp_drake.arms.tree_table import tree_table
from nsimp_drake.control.gains import NullSpaceImpedanceGains
from nsimp_drake.control.law import NullSpaceImpedanceLaw, TaskReference
from nsimp_drake.control.rigid_body_kernel import tree_mass_matrix_and_jacobian, tree_terms

TOLERANCE = 1e-12
TERMS = ("B", "Cv", "g", "J", "Jdot_v", "X_WE")


def arm_plant(name: str, payload: bool):
    return make_arm_model_plant(np.array([0.01, -0.02, 0.12]),
                                PayloadConfig(mass_kg=2.5) if payload else None,
                                arm=load_arm(ArmPreset(name=name)))


PLANTS = {"iiwa14": lambda: arm_plant("iiwa14", False),
          "iiwa14 with payload": lambda: arm_plant("iiwa14", True),
          "panda": lambda: arm_plant("panda", False),
          "panda with payload": lambda: arm_plant("panda", True),
          "chain of 7": lambda: make_serial_chain_plant(7),
          "chain of 20": lambda: make_serial_chain_plant(20)}


def worst_relative_error(dynamics: ArmDynamics, table: np.ndarray, states: int,
                         seed: int = 0) -> dict[str, float]:
    """max |table − plant| / max |plant| per term, over random states (q within ±π, q̇ ±2)."""
    rng = np.random.default_rng(seed)
    worst = dict.fromkeys(TERMS, 0.0)
    for _ in range(states):
        q, v = rng.uniform(-np.pi, np.pi, dynamics.n), rng.uniform(-2.0, 2.0, dynamics.n)
        plant = dynamics.terms(q, v)
        expected = (plant.B, plant.Cv, plant.g, plant.J, plant.Jdot_v,
                    plant.X_WE.GetAsMatrix34())
        for name, value, reference in zip(TERMS, tree_terms(table, q, v), expected):
            error = np.abs(value - reference).max() / np.abs(reference).max()
            worst[name] = max(worst[name], error)
        B, J, X_WE = tree_mass_matrix_and_jacobian(table, q)
        computed = tree_terms(table, q, v)
        np.testing.assert_array_equal(B, computed[0])
        np.testing.assert_array_equal(J, computed[3])
        np.testing.assert_array_equal(X_WE, computed[5])
    return worst


@pytest.mark.parametrize("name", PLANTS)
def test_the_table_gives_the_plants_terms(name):
    dynamics = ArmDynamics(*PLANTS[name]())
    worst = worst_relative_error(dynamics, dynamics.tree, 200)
    print(f"\n{name}: worst relative error {worst}")
    assert max(worst.values()) <= TOLERANCE, worst


@pytest.mark.parametrize("wrong", ["a mass off by 1 %", "an axis reversed"])
def test_a_wrong_table_is_caught(wrong):
    dynamics = ArmDynamics(*PLANTS["iiwa14"]())
    table = dynamics.tree.copy()
    if wrong == "a mass off by 1 %":
        table[3, 17] *= 1.01
    else:
        table[3, 14:17] *= -1.0
    worst = worst_relative_error(dynamics, table, 5)
    assert max(worst.values()) > 1e6 * TOLERANCE, worst
    with pytest.raises(RuntimeError, match="differs from the plant's"):
        dynamics._check_tree(table)


def test_an_arm_with_a_prismatic_joint_has_no_table_and_the_law_reads_the_plant():
    """Four joints, one prismatic, a position task (r = 1): the kernel on the plant's terms."""
    plant = MultibodyPlant(0.0)
    inertia = SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.2, 0.3)
    bodies = [plant.AddRigidBody(f"link{i}", inertia) for i in range(4)]
    parents = [plant.world_frame()] + [
        plant.AddFrame(FixedOffsetFrame(f"end{i}", body.body_frame(),
                                        RigidTransform([0.0, 0.1, 0.3])))
        for i, body in enumerate(bodies)]
    for i, (kind, axis) in enumerate(((RevoluteJoint, [0, 0, 1]), (PrismaticJoint, [1, 0, 0]),
                                      (RevoluteJoint, [0, 1, 0]), (RevoluteJoint, [1, 0, 0]))):
        plant.AddJoint(kind(f"joint{i}", parents[i], bodies[i].body_frame(),
                            np.array(axis, float)))
    plant.Finalize()
    dynamics = ArmDynamics(plant, parents[-1])
    assert tree_table(plant, dynamics.frame_E, plant.CreateDefaultContext()) is None
    assert dynamics.tree is None
    law = NullSpaceImpedanceLaw(dynamics, NullSpaceImpedanceGains(), 3)
    assert law._tree is None and law._kernel is not None
    q, v = np.array([0.3, 0.2, -0.4, 0.5]), np.array([0.1, -0.2, 0.3, 0.1])
    X_WE = dynamics.pose(q)
    reference = TaskReference(X_WE, np.zeros(6), np.zeros(6), q)
    step = law.evaluate(q, v, reference, law.initial_estimator_state(q, v))
    twin = NullSpaceImpedanceLaw(dynamics, NullSpaceImpedanceGains(), 3, compiled=False)
    expected = twin.evaluate(q, v, reference, twin.initial_estimator_state(q, v))
    np.testing.assert_allclose(step.tau, expected.tau, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("name", ["panda with payload", "prismatic"])
def test_the_compiled_terms_and_position_are_the_plants(name):
    """What the torque sensor and the safety monitor read at every step: compiled where the
    arm has a table, the plant's own numbers where it has none."""
    if name == "prismatic":
        plant = MultibodyPlant(0.0)
        body = plant.AddRigidBody("slider", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.2, 0.3))
        plant.AddJoint(PrismaticJoint("joint", plant.world_frame(), body.body_frame(),
                                      np.array([0.0, 0.0, 1.0])))
        plant.Finalize()
        dynamics = ArmDynamics(plant, body.body_frame())
        assert dynamics.tree is None
    else:
        dynamics = ArmDynamics(*PLANTS[name]())
        assert dynamics.tree is not None
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, v = rng.uniform(-1.0, 1.0, dynamics.n), rng.uniform(-1.0, 1.0, dynamics.n)
        plant = dynamics.terms(q, v)
        expected = (plant.B, plant.Cv, plant.g, plant.J, plant.Jdot_v, plant.X_WE.GetAsMatrix34())
        for value, reference in zip(dynamics.compiled_terms(q, v), expected):
            np.testing.assert_allclose(value, reference, rtol=0.0,
                                       atol=TOLERANCE * np.abs(reference).max())
        np.testing.assert_allclose(dynamics.compiled_position(q), plant.X_WE.translation(),
                                   rtol=0.0, atol=TOLERANCE)


def test_the_compiled_batch_is_the_plants():
    """What `collect_log` reads for every logged sample."""
    dynamics = ArmDynamics(*PLANTS["iiwa14 with payload"]())
    points = np.random.default_rng(4).uniform(-2.0, 2.0, (50, dynamics.n))
    compiled = dynamics.compiled_mass_matrices_jacobians_and_poses(points)
    expected = (*dynamics.mass_matrices_and_jacobians(points), *dynamics.poses_in_world(points))
    for value, reference in zip(compiled, expected):
        np.testing.assert_allclose(value, reference, rtol=0.0,
                                   atol=TOLERANCE * np.abs(reference).max())
