"""Cross-checks of `nsimp_drake.arms.dynamics.ArmDynamics` against Pinocchio on the same URDF.

Both libraries load the same URDF, for each of the project's arms (models/iiwa14/iiwa14.urdf
and models/panda/panda.urdf; every model test runs once per arm). Drake adds each
actuator's reflected rotor inertia (rotor_inertia × gear_ratio²) to the mass matrix;
Pinocchio ignores <transmission>, so its `model.armature` is set from the Drake plant's
actuators (the numbers are not written here). Frame E is the arm's flange (`iiwa_link_ee`,
`panda_link8`) offset by `P_FE_F` along the flange's z axis in both models.

Every term of `ArmDynamics.terms(q, v)` and `coriolis_times` is compared at
`NUM_STATES` seeded random states (q uniform within the joint limits, v uniform in
±`V_MAX`). Tolerance (see `assert_close`): the largest absolute entry-wise error must
not exceed `RTOL × max(1, max |reference|)`, i.e. relative to the term's scale at that
state, with a floor of one SI unit so that terms which happen to be tiny are held to
an absolute 1e-9.

The worst errors observed (Drake 1.51, Pinocchio 4.1, 50 states) were ~1e-14 of the
term's scale for B, g, C v, C w, J, J̇ q̇ and X_WE, and ~2e-12 for Ḃ and Cᵀ q̇ (limited
by the 6th-order finite difference of B along v).
"""

from __future__ import annotations

import numpy as np
import pinocchio
import pytest
from pydrake.autodiffutils import InitializeAutoDiff
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    JacobianWrtVariable,
    JointActuatorIndex,
    RpyFloatingJoint,
    SpatialInertia,
)

from nsimp_drake.arms.config import PRESETS, ArmPreset, load_arm
from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.arms.iiwa14 import FLANGE_FRAME as FLANGE_FRAME_NAME
from nsimp_drake.arms.model_file import (
    END_EFFECTOR_FRAME_NAME,
    add_iiwa,
    make_arm_model_plant,
    make_parser,
)
from nsimp_drake.control.model_terms import linear_first

N = 7
JOINT_NAMES = {"iiwa14": [f"iiwa_joint_{i}" for i in range(1, N + 1)],
               "panda": [f"panda_joint{i}" for i in range(1, N + 1)]}
P_FE_F = np.array([0.0, 0.0, 0.1])
NUM_STATES = 50
V_MAX = 2.0  # [rad/s]
RTOL = 1e-9
SEED = 20250101


WORST: dict[str, tuple[float, float]] = {}
"""Per compared quantity: (worst absolute error, worst error / scale); printed with -s."""


def assert_close(actual, reference, what, rtol=RTOL):
    """max |actual − reference| ≤ rtol · max(1, max |reference|); returns the relative error."""
    actual, reference = np.asarray(actual, float), np.asarray(reference, float)
    assert actual.shape == reference.shape, (what, actual.shape, reference.shape)
    scale = max(1.0, float(np.max(np.abs(reference))))
    error = float(np.max(np.abs(actual - reference)))
    previous = WORST.get(what, (0.0, 0.0))
    WORST[what] = (max(previous[0], error), max(previous[1], error / scale))
    assert error <= rtol * scale, f"{what}: max error {error:.3e} > {rtol:.0e} × scale {scale:.3e}"
    return error / scale


@pytest.fixture(scope="module", autouse=True)
def print_worst_errors():
    yield
    print("\nworst errors (absolute, relative to max(1, scale)):")
    for what, (absolute, relative) in WORST.items():
        print(f"  {what:32s} {absolute:9.2e} {relative:9.2e}")


def rate_along(values_ad) -> np.ndarray:
    """The single directional derivative carried by an array of AutoDiffXd (0 if none)."""
    return np.vectorize(
        lambda x: x.derivatives()[0] if x.derivatives().size else 0.0, otypes=[float]
    )(values_ad)


# ----------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module", params=list(PRESETS))
def arm(request):
    """Each of the project's arms in turn."""
    return load_arm(ArmPreset(name=request.param))


@pytest.fixture(scope="module")
def drake_arm(arm):
    plant, frame_E = make_arm_model_plant(p_FE_F=P_FE_F, arm=arm)
    return plant, frame_E, ArmDynamics(plant, frame_E)


def reflected_inertias(plant) -> np.ndarray:
    """rotor_inertia × gear_ratio² of each actuator, indexed by its joint's velocity index."""
    armature = np.zeros(plant.num_velocities())
    for i in range(plant.num_actuators()):
        actuator = plant.get_joint_actuator(JointActuatorIndex(i))
        armature[actuator.joint().velocity_start()] = (
            actuator.default_rotor_inertia() * actuator.default_gear_ratio() ** 2
        )
    return armature


@pytest.fixture(scope="module")
def pin_arm(arm, drake_arm):
    """(model, data, frame id of E) of the Pinocchio model of the same URDF."""
    plant, _, _ = drake_arm
    model = pinocchio.buildModelFromUrdf(str(arm.path))
    model.armature = reflected_inertias(plant)
    flange_id = model.getFrameId(arm.flange_frame)
    assert flange_id < model.nframes, "Pinocchio has no flange frame"
    flange = model.frames[flange_id]
    # Pinocchio 4: Frame(name, parent_joint, parent_frame, placement (w.r.t. the joint), type).
    frame_E = pinocchio.Frame(
        END_EFFECTOR_FRAME_NAME,
        flange.parentJoint,
        flange_id,
        flange.placement * pinocchio.SE3(np.eye(3), P_FE_F),
        pinocchio.FrameType.OP_FRAME,
    )
    frame_id = model.addFrame(frame_E)
    return model, model.createData(), frame_id


@pytest.fixture(scope="module")
def states(drake_arm):
    plant, _, _ = drake_arm
    rng = np.random.default_rng(SEED)
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    return [
        (rng.uniform(lower, upper), rng.uniform(-V_MAX, V_MAX, N)) for _ in range(NUM_STATES)
    ]


# --------------------------------------------------------------- the two models agree


def test_joint_order_matches(arm, drake_arm, pin_arm):
    """Both models order q and v as joints 1..7 (e.g. iiwa_joint_1..7), one coordinate per joint."""
    plant, _, _ = drake_arm
    model, _, _ = pin_arm
    assert (plant.num_positions(), plant.num_velocities()) == (N, N)
    assert (model.nq, model.nv) == (N, N)
    assert list(model.names)[1:] == JOINT_NAMES[arm.name] == arm.joint_names()
    for i, name in enumerate(JOINT_NAMES[arm.name]):
        joint_drake = plant.GetJointByName(name)
        joint_pin = model.joints[model.getJointId(name)]
        assert joint_drake.position_start() == joint_pin.idx_q == i
        assert joint_drake.velocity_start() == joint_pin.idx_v == i
        assert joint_drake.num_positions() == joint_pin.nq == 1
    np.testing.assert_array_equal(plant.GetPositionLowerLimits(), model.lowerPositionLimit)
    np.testing.assert_array_equal(plant.GetPositionUpperLimits(), model.upperPositionLimit)
    np.testing.assert_array_equal(plant.gravity_field().gravity_vector(), model.gravity.linear)


def test_armature_comes_from_the_plant_and_matters(drake_arm, pin_arm, states):
    """The reflected inertias are non-trivial, and Drake's B − Pinocchio's rigid-body B
    (armature zero) is exactly diag(armature)."""
    plant, _, dynamics = drake_arm
    model, _, _ = pin_arm
    armature = reflected_inertias(plant)
    assert np.all(armature > 0.01)
    np.testing.assert_array_equal(model.armature, armature)
    bare = model.copy()
    bare.armature = np.zeros(N)
    bare_data = bare.createData()
    q, _ = states[0]
    M_bare = pinocchio.crba(bare, bare_data, q)
    M_bare = np.triu(M_bare) + np.triu(M_bare, 1).T
    assert_close(dynamics.mass_matrix(q) - M_bare, np.diag(armature), "B − B_rigid")


# ------------------------------------------------------------------ term by term


def pin_mass_matrix(model, data, q):
    M = pinocchio.crba(model, data, q)
    return np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle


def test_mass_matrix(drake_arm, pin_arm, states):
    _, _, dynamics = drake_arm
    model, data, _ = pin_arm
    for q, v in states:
        B_ref = pin_mass_matrix(model, data, q)
        assert_close(dynamics.terms(q, v).B, B_ref, "B")
        assert_close(dynamics.mass_matrix(q), B_ref, "mass_matrix")


def test_gravity(drake_arm, pin_arm, states):
    _, _, dynamics = drake_arm
    model, data, _ = pin_arm
    for q, v in states:
        g_ref = pinocchio.computeGeneralizedGravity(model, data, q)
        assert np.max(np.abs(g_ref)) > 1.0  # a real gravity load, not a trivial zero
        assert_close(dynamics.terms(q, v).g, g_ref, "g")
        assert_close(dynamics.gravity(q), g_ref, "gravity")


def test_bias_term(drake_arm, pin_arm, states):
    """C(q, v) v = rnea(q, v, 0) − g = nonLinearEffects − g."""
    _, _, dynamics = drake_arm
    model, data, _ = pin_arm
    for q, v in states:
        g_ref = pinocchio.computeGeneralizedGravity(model, data, q)
        Cv_ref = pinocchio.rnea(model, data, q, v, np.zeros(N)) - g_ref
        assert_close(pinocchio.nonLinearEffects(model, data, q, v) - g_ref, Cv_ref, "nle")
        assert_close(dynamics.terms(q, v).Cv, Cv_ref, "C v")
        assert_close(dynamics.bias(q, v), Cv_ref, "bias")
        C = pinocchio.computeCoriolisMatrix(model, data, q, v)
        assert_close(C @ v, Cv_ref, "Pinocchio's own C v")


def test_coriolis_times_vector_and_matrix(drake_arm, pin_arm, states):
    """The polarization C(q,v) w = ¼[c(q,v+w) − c(q,v−w)] of DESIGN.md §1 is Pinocchio's
    Christoffel-form Coriolis matrix, applied to a vector and to a matrix of columns."""
    _, _, dynamics = drake_arm
    model, data, _ = pin_arm
    rng = np.random.default_rng(SEED + 1)
    for q, v in states:
        C = pinocchio.computeCoriolisMatrix(model, data, q, v).copy()
        w = rng.uniform(-V_MAX, V_MAX, N)
        W = rng.uniform(-V_MAX, V_MAX, (N, 4))
        assert_close(dynamics.coriolis_times(q, v, w), C @ w, "C w")
        CW = dynamics.coriolis_times(q, v, W)
        assert CW.shape == (N, 4)
        assert_close(CW, C @ W, "C W")
        assert_close(dynamics.coriolis_times(q, v, W[:, :1]), C @ W[:, :1], "C W (one column)")
        assert_close(dynamics.coriolis_times(q, v, v), C @ v, "C v via polarization")


def test_coriolis_times_is_not_the_bias_of_w(drake_arm, states):
    """Sanity: C(q,v) w differs from c(q,w) (a wrong 'Coriolis of w' would pass otherwise)."""
    _, _, dynamics = drake_arm
    q, v = states[0]
    w = np.roll(v, 3)
    assert np.max(np.abs(dynamics.coriolis_times(q, v, w) - dynamics.bias(q, w))) > 1e-2


def test_jacobian(drake_arm, pin_arm, states):
    """J (linear rows first) = Pinocchio's frame Jacobian in LOCAL_WORLD_ALIGNED, as is."""
    _, _, dynamics = drake_arm
    model, data, frame_id = pin_arm
    for q, v in states:
        J_ref = pinocchio.computeFrameJacobian(model, data, q, frame_id,
                                               pinocchio.LOCAL_WORLD_ALIGNED)
        assert_close(dynamics.terms(q, v).J, J_ref, "J")
        assert_close(dynamics.jacobian(q), J_ref, "jacobian")
        pinocchio.forwardKinematics(model, data, q, v)
        V_ref = pinocchio.getFrameVelocity(model, data, frame_id, pinocchio.LOCAL_WORLD_ALIGNED)
        assert_close(dynamics.jacobian(q) @ v, V_ref.vector, "J v")


def test_linear_first():
    angular_first = np.arange(12.0).reshape(6, 2)
    np.testing.assert_array_equal(linear_first(angular_first)[:3], angular_first[3:])
    np.testing.assert_array_equal(linear_first(angular_first)[3:], angular_first[:3])


def test_jacobian_dot_times_v(drake_arm, pin_arm, states):
    """J̇ q̇ = Pinocchio's classical acceleration of E at zero joint acceleration.

    Drake's CalcBiasSpatialAcceleration is the bias of the time derivative of E's
    (ω, v) in W, i.e. the classical acceleration; Pinocchio's spatial acceleration
    differs by ω × v and is checked to be far off.
    """
    _, _, dynamics = drake_arm
    model, data, frame_id = pin_arm
    largest_spatial_gap = 0.0
    for q, v in states:
        pinocchio.forwardKinematics(model, data, q, v, np.zeros(N))
        classical = pinocchio.getFrameClassicalAcceleration(model, data, frame_id,
                                                            pinocchio.LOCAL_WORLD_ALIGNED)
        spatial = pinocchio.getFrameAcceleration(model, data, frame_id,
                                                 pinocchio.LOCAL_WORLD_ALIGNED)
        Jdot_v = dynamics.terms(q, v).Jdot_v
        assert_close(Jdot_v, classical.vector, "J̇ q̇")
        largest_spatial_gap = max(largest_spatial_gap,
                                  float(np.max(np.abs(Jdot_v - spatial.vector))))
    assert largest_spatial_gap > 1.0


def test_jacobian_dot_times_v_against_autodiff(drake_arm, states):
    """J̇ q̇ = (dJ/dt along v) v with dJ/dt from Drake's AutoDiffXd plant."""
    plant, _, dynamics = drake_arm
    plant_ad = plant.ToAutoDiffXd()
    context_ad = plant_ad.CreateDefaultContext()
    frame_E_ad = plant_ad.GetFrameByName(END_EFFECTOR_FRAME_NAME)
    for q, v in states[:10]:
        plant_ad.SetPositions(context_ad, InitializeAutoDiff(q, v[:, None]).ravel())
        J_ad = plant_ad.CalcJacobianSpatialVelocity(
            context_ad, JacobianWrtVariable.kV, frame_E_ad, np.zeros(3),
            plant_ad.world_frame(), plant_ad.world_frame())
        Jdot = linear_first(rate_along(J_ad))
        assert_close(dynamics.terms(q, v).Jdot_v, Jdot @ v, "J̇ q̇ (autodiff)")


def test_pose(drake_arm, pin_arm, states):
    _, _, dynamics = drake_arm
    model, data, frame_id = pin_arm
    for q, v in states:
        pinocchio.forwardKinematics(model, data, q)
        pinocchio.updateFramePlacements(model, data)
        X_ref = data.oMf[frame_id].homogeneous
        assert_close(dynamics.terms(q, v).X_WE.GetAsMatrix4(), X_ref, "X_WE")
        assert_close(dynamics.pose(q).GetAsMatrix4(), X_ref, "pose")


def test_pose_offset_is_along_flange_z(arm, drake_arm, pin_arm, states):
    """Frame E sits 0.1 m along the flange's z axis (not, e.g., along world z)."""
    _, _, dynamics = drake_arm
    model, data, _ = pin_arm
    flange_id = model.getFrameId(arm.flange_frame)
    q, _ = states[0]
    pinocchio.framesForwardKinematics(model, data, q)
    X_WF = data.oMf[flange_id]
    expected = X_WF.translation + X_WF.rotation @ P_FE_F
    assert_close(dynamics.pose(q).translation(), expected, "p_WE")


# ------------------------------------------------------------ Ḃ and Cᵀ q̇ (DESIGN §1)


def mass_matrix_rate(dynamics, q, v, step=1e-2):
    """Ḃ along v by a 6th-order central difference (truncation ~ step⁶ ≈ 1e-12)."""
    speed = np.linalg.norm(v)
    u = v / speed
    weights = {1: 45.0, 2: -9.0, 3: 1.0}
    total = sum(w * (dynamics.mass_matrix(q + k * step * u) - dynamics.mass_matrix(q - k * step * u))
                for k, w in weights.items())
    return total * speed / (60.0 * step)


def test_mass_matrix_rate_is_C_plus_C_transpose(drake_arm, pin_arm, states):
    """Ḃ (finite difference of Drake's B along v) = C + Cᵀ (Pinocchio, Christoffel form).

    Also checks the difference against Drake's AutoDiffXd derivative of B, to show the
    finite difference itself is accurate.
    """
    plant, _, dynamics = drake_arm
    model, data, _ = pin_arm
    plant_ad = plant.ToAutoDiffXd()
    context_ad = plant_ad.CreateDefaultContext()
    for k, (q, v) in enumerate(states):
        C = pinocchio.computeCoriolisMatrix(model, data, q, v).copy()
        B_dot = mass_matrix_rate(dynamics, q, v)
        assert_close(B_dot, C + C.T, "Ḃ vs C + Cᵀ")
        if k < 10:
            plant_ad.SetPositions(context_ad, InitializeAutoDiff(q, v[:, None]).ravel())
            B_dot_ad = rate_along(plant_ad.CalcMassMatrix(context_ad))
            assert_close(B_dot, B_dot_ad, "Ḃ finite difference vs autodiff")


def test_coriolis_transpose_times_v(drake_arm, pin_arm, states):
    """Cᵀ q̇ = Ḃ q̇ − C q̇ (DESIGN §1), using only Drake terms on the right."""
    _, _, dynamics = drake_arm
    model, data, _ = pin_arm
    for q, v in states:
        C = pinocchio.computeCoriolisMatrix(model, data, q, v).copy()
        rhs = mass_matrix_rate(dynamics, q, v) @ v - dynamics.terms(q, v).Cv
        assert_close(rhs, C.T @ v, "Cᵀ q̇")


# ----------------------------------------------------------------------- rejections


def test_rejects_plant_that_is_not_finalized():
    plant = MultibodyPlant(0.0)
    add_iiwa(plant)
    with pytest.raises(ValueError, match="finalized"):
        ArmDynamics(plant, plant.GetFrameByName(FLANGE_FRAME_NAME))


def test_rejects_floating_base_body():
    plant = MultibodyPlant(0.0)
    body = plant.AddRigidBody("box", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
    plant.Finalize()  # the free body gets a quaternion floating joint: 7 q, 6 v
    assert (plant.num_positions(), plant.num_velocities()) == (7, 6)
    with pytest.raises(ValueError, match="fixed-base"):
        ArmDynamics(plant, body.body_frame())


def test_rejects_floating_base_arm():
    """The iiwa with its base not welded to the world (14 q, 13 v)."""
    plant = MultibodyPlant(0.0)
    make_parser(plant).AddModels(url="package://nsimp_models/iiwa14/iiwa14.urdf")
    plant.Finalize()
    assert plant.num_positions() == N + 7 and plant.num_velocities() == N + 6
    with pytest.raises(ValueError, match="one-degree-of-freedom joints"):
        ArmDynamics(plant, plant.GetFrameByName(FLANGE_FRAME_NAME))


def test_rejects_rpy_floating_base_arm():
    """An iiwa on a 6-dof RpyFloatingJoint has 13 q and 13 v, yet is not a fixed-base arm."""
    plant = MultibodyPlant(0.0)
    make_parser(plant).AddModels(url="package://nsimp_models/iiwa14/iiwa14.urdf")
    plant.AddJoint(RpyFloatingJoint("base", plant.world_frame(),
                                    plant.GetFrameByName("iiwa_link_0")))
    plant.Finalize()
    assert plant.num_positions() == plant.num_velocities() == N + 6
    with pytest.raises(ValueError):
        ArmDynamics(plant, plant.GetFrameByName(FLANGE_FRAME_NAME))


def test_accepts_the_welded_arm_with_a_weld_offset():
    """A fixed base away from the origin is fine: the pose is reported in W."""
    plant = MultibodyPlant(0.0)
    add_iiwa(plant, RigidTransform([0.3, -0.2, 0.5]))
    plant.Finalize()
    dynamics = ArmDynamics(plant, plant.GetFrameByName(FLANGE_FRAME_NAME))
    np.testing.assert_allclose(dynamics.pose(np.zeros(N)).translation(), [0.3, -0.2, 1.806],
                               atol=1e-12)

