"""The table of a plant's parameters that `control.rigid_body_kernel` evaluates.

`tree_table` reads every number from the MultibodyPlant and its context: the joints'
frames and axes, the bodies' spatial inertias, the actuators' reflected inertias and the
gravity field. It merges each welded body into the body it is welded to, so that the table
has one entry per revolute joint. Arms with any other moving joint (prismatic, ball, ...)
have no table; their terms come from the plant alone.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, Frame

__all__ = ["tree_table"]


def tree_table(plant: MultibodyPlant, frame_E: Frame, context) -> np.ndarray | None:
    """The table `control.rigid_body_kernel` evaluates for `plant` and E (in `context`), or
    None where the arm has a moving joint that is not revolute (module docstring)."""
    # Imported here: it imports numba, which only a compiled model needs.
    from nsimp_drake.control.rigid_body_kernel import TABLE_COLUMNS

    joints = [plant.get_joint(index) for index in plant.GetJointIndices()]
    if any(joint.type_name() not in ("revolute", "weld") for joint in joints):
        return None
    by_child = {joint.child_body().index(): joint for joint in joints}
    world = plant.world_body().index()
    if any(BodyIndex(index) not in by_child for index in range(plant.num_bodies())
           if BodyIndex(index) != world):
        return None  # a free body: not a fixed-base arm
    # Each body's owner, the table row it belongs to (None: the world), and its pose in the
    # owner's frame M.
    owner: dict = {world: (None, RigidTransform())}
    order: list = []  # the revolute joints, parents first

    def locate(body_index):
        if body_index in owner:
            return owner[body_index]
        joint = by_child[body_index]
        parent_entry, X_OP = locate(joint.parent_body().index())
        X_PF = joint.frame_on_parent().CalcPoseInBodyFrame(context)
        X_CM = joint.frame_on_child().CalcPoseInBodyFrame(context)
        if joint.type_name() == "weld":
            owner[body_index] = (parent_entry, X_OP @ X_PF @ joint.X_FM() @ X_CM.inverse())
        else:
            order.append((joint, parent_entry, X_OP @ X_PF))
            owner[body_index] = (len(order) - 1, X_CM.inverse())
        return owner[body_index]

    for index in range(plant.num_bodies()):
        locate(BodyIndex(index))
    count = len(order)
    table = np.zeros((count + 1, TABLE_COLUMNS))
    for k, (joint, entry, X_PF) in enumerate(order):
        table[k, 0] = -1 if entry is None else entry
        table[k, 1] = joint.velocity_start()
        table[k, 2:11] = X_PF.rotation().matrix().ravel()
        table[k, 11:14] = X_PF.translation()
        table[k, 14:17] = joint.revolute_axis()

    # Each entry's mass, first moment and rotational inertia about its origin, in its M.
    moment, inertia = np.zeros((count, 3)), np.zeros((count, 3, 3))
    for index in range(plant.num_bodies()):
        body = plant.get_body(BodyIndex(index))
        entry, X_MB = owner[body.index()]
        if entry is None:
            continue
        M_BMo_M = body.CalcSpatialInertiaInBodyFrame(context).ReExpress(
            X_MB.rotation()).Shift(-X_MB.translation())
        table[entry, 17] += M_BMo_M.get_mass()
        moment[entry] += M_BMo_M.get_mass() * M_BMo_M.get_com()
        inertia[entry] += M_BMo_M.CalcRotationalInertia().CopyToFullMatrix3()
    for k in range(count):
        mass = table[k, 17]
        com = moment[k] / mass if mass > 0.0 else np.zeros(3)
        table[k, 18:21] = com
        # Parallel axis theorem: from the origin to the centre of mass.
        table[k, 21:30] = (inertia[k] - mass * (com.dot(com) * np.eye(3)
                                                - np.outer(com, com))).ravel()

    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        rows = np.flatnonzero(table[:count, 1] == actuator.joint().velocity_start())
        table[rows, 30] += actuator.calc_reflected_inertia(context)

    entry_E, X_ME = owner[frame_E.body().index()]
    if entry_E is None:
        return None  # E does not move with any joint
    X_ME = X_ME @ frame_E.CalcPoseInBodyFrame(context)
    table[count, 0] = entry_E
    table[count, 1:10] = X_ME.rotation().matrix().ravel()
    table[count, 10:13] = X_ME.translation()
    table[count, 13:16] = plant.gravity_field().gravity_vector()
    return table
