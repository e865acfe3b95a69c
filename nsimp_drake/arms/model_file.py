"""Adding an arm to a MultibodyPlant, with its tool frame E and a payload, with no network access.

Every function takes the `Arm` (from `arms.config.load_arm`); `None` means the default arm.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, Frame, ModelInstanceIndex

from nsimp_drake.arms.arm import Arm
from nsimp_drake.arms.config import ArmPreset, default_arm, load_arm
from nsimp_drake.arms.parsing import MODELS_DIR, make_parser
from nsimp_drake.arms.payload import PayloadConfig, add_payload

__all__ = ["END_EFFECTOR_FRAME_NAME", "MODELS_DIR", "add_end_effector_frame", "add_flange_payload",
           "add_iiwa", "make_arm_model_plant", "make_parser"]

END_EFFECTOR_FRAME_NAME = "E"


def add_iiwa(plant: MultibodyPlant, X_WBase: RigidTransform | None = None) -> ModelInstanceIndex:
    """Adds the iiwa 14 to `plant`, its base link welded to the world at `X_WBase`."""
    instance, _ = load_arm(ArmPreset(name="iiwa14")).add_to(plant, X_WBase)
    return instance


def add_end_effector_frame(plant: MultibodyPlant, p_FE_F: np.ndarray,
                           instance: ModelInstanceIndex | None = None, *, arm: Arm | None = None
                           ) -> Frame:
    """Adds frame E, the arm's flange frame F offset by the tool point `p_FE_F` [m]."""
    name = (arm or default_arm()).flange_frame
    flange = plant.GetFrameByName(name) if instance is None else plant.GetFrameByName(name, instance)
    return plant.AddFrame(
        FixedOffsetFrame(END_EFFECTOR_FRAME_NAME, flange, RigidTransform(np.asarray(p_FE_F, float)))
    )


def add_flange_payload(plant: MultibodyPlant, payload: PayloadConfig, *, arm: Arm | None = None
                       ) -> None:
    """Welds `payload` (if its mass is positive) to the arm's flange."""
    add_payload(plant, payload, (arm or default_arm()).flange_frame)


def make_arm_model_plant(p_FE_F: np.ndarray, payload: PayloadConfig | None = None,
                         time_step: float = 0.0, *, arm: Arm | None = None
                         ) -> tuple[MultibodyPlant, Frame]:
    """A finalized plant holding only the arm (and optionally a payload), plus its frame E.

    This is the model a controller owns; it may differ from the simulated plant.
    """
    arm = arm or default_arm()
    plant = MultibodyPlant(time_step)
    arm.add_to(plant)
    frame_E = add_end_effector_frame(plant, p_FE_F, arm=arm)
    if payload is not None:
        add_flange_payload(plant, payload, arm=arm)
    plant.Finalize()
    return plant, frame_E


def critical_cartesian_damping(arm: Arm, K, p_FE_F, q=None) -> list[float]:
    """D = 2 √(K Λ̄), rounded to 2 significant digits [N s/m ×3, N m s/rad ×3].

    `K` is the 6-entry stiffness diagonal [N/m ×3, N m/rad ×3]; Λ̄ the mean of the
    translational, then of the rotational, diagonal entries of the task-space inertia
    Λ(q) = (J B⁻¹ Jᵀ)⁻¹ of frame E (`p_FE_F` [m] from the flange) at `q` [rad] (by default
    the arm's default posture). Fixed gains cannot damp Λ(q) critically everywhere; this
    does it on average at one posture.
    """
    from nsimp_drake.arms.dynamics import ArmDynamics

    plant, frame_E = make_arm_model_plant(p_FE_F, arm=arm)
    dynamics = ArmDynamics(plant, frame_E)
    q = arm.default_posture() if q is None else np.asarray(q, float)
    J, B = dynamics.jacobian(q), dynamics.mass_matrix(q)
    diagonal = np.diag(np.linalg.inv(J @ np.linalg.solve(B, J.T)))
    inertia = np.repeat([diagonal[:3].mean(), diagonal[3:].mean()], 3)
    return [float(f"{value:.2g}") for value in 2.0 * np.sqrt(np.asarray(K, float) * inertia)]
