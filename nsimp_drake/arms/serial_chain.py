"""A synthetic serial arm of n revolute joints, for measuring how a law's cost grows with n.

Not a real robot: n links of the same length and mass, each a solid cylinder along its
parent's z axis, joined by revolute joints whose axes cycle z, y, x, so that for n ≥ 6
the Jacobian of the tip frame E has full rank at a generic configuration. Built in code,
so it needs no model file.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    Frame,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
    UnitInertia,
)

__all__ = ["make_serial_chain_plant"]

_AXES = (np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0]))


def make_serial_chain_plant(n: int, link_length_m: float = 0.15, link_mass_kg: float = 2.0
                            ) -> tuple[MultibodyPlant, Frame]:
    """A finalized continuous-time plant of the chain, and its tip frame E (at the last link's end).

    Each link is a cylinder of `link_length_m` [m] and `link_mass_kg` [kg], its center of mass at
    its middle; the first joint sits at the world origin.
    """
    if n < 1:
        raise ValueError(f"a chain needs at least one joint, got n = {n}")
    plant = MultibodyPlant(0.0)
    half = np.array([0.0, 0.0, 0.5 * link_length_m])
    # A solid cylinder, so that a joint turning a link about its own axis still moves inertia.
    unit = UnitInertia.SolidCylinder(0.2 * link_length_m, link_length_m, np.array([0.0, 0.0, 1.0]))
    parent = plant.world_frame()
    offset = RigidTransform()
    for i in range(n):
        inertia = SpatialInertia.MakeFromCentralInertia(
            link_mass_kg, half, RotationalInertia(*(link_mass_kg * unit.get_moments()), 0, 0, 0))
        body = plant.AddRigidBody(f"link{i + 1}", inertia)
        joint_frame = plant.AddFrame(FixedOffsetFrame(f"joint{i + 1}_parent", parent, offset))
        plant.AddJoint(RevoluteJoint(f"joint{i + 1}", joint_frame, body.body_frame(), _AXES[i % 3]))
        parent, offset = body.body_frame(), RigidTransform(2.0 * half)
    frame_E = plant.AddFrame(FixedOffsetFrame("E", parent, offset))
    plant.Finalize()
    return plant, frame_E
