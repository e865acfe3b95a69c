"""The model of the reference arm that the unit tests share: the iiwa with the seed's tool
point, 0.1 m along the flange's z axis, its dynamics, and its position and velocity limits."""

from __future__ import annotations

from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.arms.model_file import make_arm_model_plant

P_FE_F = [0.0, 0.0, 0.1]  # [m]
PLANT, FRAME_E = make_arm_model_plant(p_FE_F=P_FE_F)
DYNAMICS = ArmDynamics(PLANT, FRAME_E)
LOWER, UPPER = PLANT.GetPositionLowerLimits(), PLANT.GetPositionUpperLimits()  # [rad]
V_LIMIT = PLANT.GetVelocityUpperLimits()  # [rad/s]
