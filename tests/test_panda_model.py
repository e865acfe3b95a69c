"""Tests of the hand-written Franka Emika Panda description (models/panda/panda.urdf).

It must load in Drake (through package://nsimp_models, offline, strict parsing) and in
Pinocchio, match Franka's published kinematics (the FCI's modified-DH table, flange at
0.107 m), carry the data sheet's limits, and have physically valid inertias (Gaz et al.
2019's feasible parameters). `tests/test_dynamics_vs_pinocchio.py` compares every term of
`ArmDynamics` on it with Pinocchio.
"""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio
import pytest
from pydrake.geometry import Role
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, JointActuatorIndex
from pydrake.systems.framework import DiagramBuilder

MODELS = Path(__file__).resolve().parents[1] / "models"
URDF = MODELS / "panda" / "panda.urdf"
URL = "package://nsimp_models/panda/panda.urdf"

N = 7
JOINTS = [f"panda_joint{i}" for i in range(1, N + 1)]
LINKS = [f"panda_link{i}" for i in range(N + 1)]
FLANGE = "panda_link8"

# Franka FCI, "Robot and interface specifications": modified (Craig) DH, a_{i-1}, d_i, α_{i-1}.
DH_A = np.array([0, 0, 0, 0.0825, -0.0825, 0, 0.088])
DH_D = np.array([0.333, 0, 0.316, 0, 0.384, 0, 0])
DH_ALPHA = np.array([0, -np.pi / 2, np.pi / 2, np.pi / 2, -np.pi / 2, np.pi / 2, np.pi / 2])
D_FLANGE = 0.107
# The same page / the Panda data sheet.
Q_MIN = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
Q_MAX = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
DQ_MAX = np.array([2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100])
TAU_MAX = np.array([87, 87, 87, 87, 12, 12, 12], dtype=float)
# Our estimates (Franka publishes none).
ROTOR_INERTIA = np.array([2.0e-5] * 4 + [5.0e-6] * 3)
GEAR_RATIO = np.full(N, 100.0)
REFLECTED = ROTOR_INERTIA * GEAR_RATIO**2
# Gaz et al. 2019, feasible parameters, links 1..7 (the base: our estimate).
MASSES = {"panda_link0": 2.0, "panda_link1": 4.970684, "panda_link2": 0.646926,
          "panda_link3": 3.228604, "panda_link4": 3.587895, "panda_link5": 1.225946,
          "panda_link6": 1.666555, "panda_link7": 0.735522}
Q_READY = np.array([0, -0.785, 0, -2.356, 0, 1.571, 0.785])
# Each link's span at q = 0 in the base frame, from its joint (or the previous housing) to
# the next joint (link 7: to the flange); every visual's centre must lie along it.
SPANS = {
    "panda_link0": ((0, 0, 0), (0, 0, 0.14)),
    "panda_link1": ((0, 0, 0.14), (0, 0, 0.333)),
    "panda_link2": ((0, 0, 0.333), (0, 0, 0.56)),
    "panda_link3": ((0, 0, 0.56), (0.0825, 0, 0.649)),
    "panda_link4": ((0.0825, 0, 0.649), (0, 0, 0.75)),
    "panda_link5": ((0, 0, 0.75), (0, 0, 1.033)),
    "panda_link6": ((0, 0, 1.033), (0.088, 0, 1.033)),
    "panda_link7": ((0.088, 0, 1.033), (0.088, 0, 0.926)),
}


def _rot_x(a):
    T = np.eye(4)
    T[1:3, 1:3] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    return T


def _rot_z(a):
    T = np.eye(4)
    T[0:2, 0:2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    return T


def _trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T


def dh_frames(q):
    """Base-frame poses of the modified-DH frames 1..7 and of the flange (Craig's convention)."""
    T, out = np.eye(4), []
    for i in range(N):
        T = T @ _rot_x(DH_ALPHA[i]) @ _trans(DH_A[i], 0, 0) @ _rot_z(q[i]) @ _trans(0, 0, DH_D[i])
        out.append(T.copy())
    return out + [T @ _trans(0, 0, D_FLANGE)]


def make_plant(plant=None, urdf_text=None):
    """A finalized continuous plant with the Panda welded at panda_link0 (strict parsing)."""
    plant = MultibodyPlant(0.0) if plant is None else plant
    parser = Parser(plant)
    parser.SetStrictParsing()
    parser.package_map().AddPackageXml(str(MODELS / "package.xml"))
    if urdf_text is None:
        parser.AddModels(url=URL)
    else:
        parser.AddModelsFromString(urdf_text, "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("panda_link0"))
    plant.Finalize()
    return plant


def random_qs(count=20, seed=20240607):
    return np.random.default_rng(seed).uniform(Q_MIN, Q_MAX, size=(count, N))


@pytest.fixture(scope="module")
def plant():
    return make_plant()


@pytest.fixture(scope="module")
def pin_model():
    model = pinocchio.buildModelFromUrdf(str(URDF))
    model.armature = REFLECTED.copy()
    return model


def test_structure_and_joint_order(plant):
    assert (plant.num_positions(), plant.num_velocities(), plant.num_actuators()) == (N, N, N)
    for name in LINKS + [FLANGE]:
        assert plant.HasBodyNamed(name)
    for i, name in enumerate(JOINTS):
        joint = plant.GetJointByName(name)
        assert joint.type_name() == "revolute" and joint.position_start() == i
        np.testing.assert_array_equal(joint.revolute_axis(), [0.0, 0.0, 1.0])
    assert plant.GetJointByName("panda_joint8").type_name() == "weld"


def test_limits_and_actuators_read_back_as_published(plant):
    np.testing.assert_array_equal(plant.GetPositionLowerLimits(), Q_MIN)
    np.testing.assert_array_equal(plant.GetPositionUpperLimits(), Q_MAX)
    np.testing.assert_array_equal(plant.GetVelocityUpperLimits(), DQ_MAX)
    np.testing.assert_array_equal(plant.GetVelocityLowerLimits(), -DQ_MAX)
    for i in range(N):
        actuator = plant.get_joint_actuator(JointActuatorIndex(i))
        assert actuator.name() == f"panda_motor_{i + 1}" and actuator.joint().name() == JOINTS[i]
        assert actuator.effort_limit() == TAU_MAX[i]
        assert actuator.default_rotor_inertia() == ROTOR_INERTIA[i]
        assert actuator.default_gear_ratio() == GEAR_RATIO[i]


def test_reflected_inertia_is_on_the_mass_matrix_diagonal(plant):
    context, bare = plant.CreateDefaultContext(), plant.CreateDefaultContext()
    q = random_qs(1, seed=1)[0]
    plant.SetPositions(context, q)
    plant.SetPositions(bare, q)
    for i in range(N):
        plant.get_joint_actuator(JointActuatorIndex(i)).SetRotorInertia(bare, 0.0)
    difference = plant.CalcMassMatrix(context) - plant.CalcMassMatrix(bare)
    np.testing.assert_allclose(difference, np.diag(REFLECTED), atol=1e-13)


def test_kinematics_is_franka_dh(plant):
    """Every link frame i is the modified-DH frame i, and the flange is 0.107 m beyond frame 7."""
    context = plant.CreateDefaultContext()
    frames = [plant.GetFrameByName(f"panda_link{i}") for i in range(1, N + 1)]
    frames.append(plant.GetFrameByName(FLANGE))
    worst = 0.0
    for q in random_qs():
        plant.SetPositions(context, q)
        for frame, T in zip(frames, dh_frames(q), strict=True):
            worst = max(worst, np.abs(frame.CalcPoseInWorld(context).GetAsMatrix4() - T).max())
    assert worst <= 1e-12, worst


def test_zero_configuration_flange_and_axes(plant):
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, np.zeros(N))
    X = plant.GetFrameByName(FLANGE).CalcPoseInWorld(context)
    np.testing.assert_allclose(X.translation(), [0.088, 0.0, 0.926], atol=1e-12)
    np.testing.assert_allclose(X.rotation().matrix()[:, 2], [0.0, 0.0, -1.0], atol=1e-12)
    axes = [plant.GetJointByName(j).frame_on_child().CalcPoseInWorld(context).rotation().matrix()[:, 2]
            for j in JOINTS]
    expected = [[0, 0, 1], [0, 1, 0], [0, 0, 1], [0, -1, 0], [0, 0, 1], [0, -1, 0], [0, 0, -1]]
    np.testing.assert_allclose(axes, expected, atol=1e-12)


def test_inertias_are_physically_valid(plant):
    total = 0.0
    for name in LINKS:
        body = plant.GetBodyByName(name)
        M = body.default_spatial_inertia()
        assert M.IsPhysicallyValid(), name
        assert body.default_mass() == MASSES[name]
        I_com = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
        moments = np.linalg.eigvalsh(I_com)
        assert moments[0] > 0.0, name  # positive definite
        assert moments[0] + moments[1] >= moments[2], name  # triangle inequality
        total += body.default_mass() if name != "panda_link0" else 0.0
    assert total == pytest.approx(16.062132, abs=1e-9)  # Gaz et al.'s links 1–7
    assert plant.GetBodyByName(FLANGE).default_mass() == 0.0


def test_pinocchio_agrees_on_mass_matrix_gravity_and_flange(plant, pin_model):
    model = pin_model
    assert (model.nq, model.nv) == (N, N) and list(model.names)[1:] == JOINTS
    np.testing.assert_array_equal(model.lowerPositionLimit, Q_MIN)
    np.testing.assert_array_equal(model.velocityLimit, DQ_MAX)
    np.testing.assert_array_equal(model.effortLimit, TAU_MAX)
    data, flange = model.createData(), model.getFrameId(FLANGE)
    context = plant.CreateDefaultContext()
    worst = {"M": 0.0, "g": 0.0, "X": 0.0}
    for q in random_qs(20, seed=99):
        M = pinocchio.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        g = pinocchio.computeGeneralizedGravity(model, data, q)
        pinocchio.framesForwardKinematics(model, data, q)
        plant.SetPositions(context, q)
        worst["M"] = max(worst["M"], np.abs(M - plant.CalcMassMatrix(context)).max())
        worst["g"] = max(worst["g"], np.abs(g + plant.CalcGravityGeneralizedForces(context)).max())
        X = plant.GetFrameByName(FLANGE).CalcPoseInWorld(context).GetAsMatrix4()
        worst["X"] = max(worst["X"], np.abs(data.oMf[flange].homogeneous - X).max())
    assert worst["M"] <= 1e-9 and worst["g"] <= 1e-9 and worst["X"] <= 1e-12, worst


def test_ready_pose_jacobian_has_full_rank(plant, pin_model):
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, Q_READY)
    J = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, plant.GetFrameByName(FLANGE),
                                          np.zeros(3), plant.world_frame(), plant.world_frame())
    sigma = np.linalg.svd(J, compute_uv=False)
    assert sigma[-1] == pytest.approx(0.2244, abs=5e-5)  # models/README.md
    data = pin_model.createData()
    J_pin = pinocchio.computeFrameJacobian(pin_model, data, Q_READY, pin_model.getFrameId(FLANGE),
                                           pinocchio.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(np.vstack((J_pin[3:], J_pin[:3])), J, atol=1e-12)


def test_visuals_sit_between_their_joints_and_there_is_no_collision_geometry():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    make_plant(plant)
    inspector = scene_graph.model_inspector()
    context = plant.CreateDefaultContext()
    for name in LINKS:
        body = plant.GetBodyByName(name)
        assert not plant.GetCollisionGeometriesForBody(body)
        visuals = plant.GetVisualGeometriesForBody(body)
        assert len(visuals) >= 2, name
        S, E = (np.array(p, float) for p in SPANS[name])
        X_WB = plant.EvalBodyPoseInWorld(context, body)
        for geometry in visuals:
            assert inspector.GetProperties(geometry, Role.kIllustration).HasProperty("phong", "diffuse")
            p = (X_WB @ inspector.GetPoseInFrame(geometry)).translation()
            t = (p - S) @ (E - S) / ((E - S) @ (E - S))
            assert -1e-9 <= t <= 1 + 1e-9, (inspector.GetName(geometry), t)
            assert np.linalg.norm(p - (S + np.clip(t, 0, 1) * (E - S))) <= 0.1


def test_the_massless_flange_and_link_1_com_height_do_not_change_the_dynamics(plant):
    """Link 1's COM height is not identifiable on a fixed base (joint 1 is vertical), and
    the massless flange frame adds nothing: M(q) and g(q) stay exactly the same."""
    text = URDF.read_text()
    start = text.index('<joint name="panda_joint8"')
    end = text.index('<link name="panda_link8"/>') + len('<link name="panda_link8"/>')
    stripped = make_plant(urdf_text=text[:start] + text[end:])
    c1z = '<origin xyz="3.875e-03 2.081e-03 -4.762e-02" rpy="0 0 0"/>'
    assert text.count(c1z) == 1
    moved = make_plant(urdf_text=text.replace(c1z, c1z.replace("-4.762e-02", "-0.175")))
    contexts = [p.CreateDefaultContext() for p in (plant, stripped, moved)]
    for q in random_qs(5, seed=7):
        M, g = [], []
        for p, context in zip((plant, stripped, moved), contexts, strict=True):
            p.SetPositions(context, q)
            M.append(p.CalcMassMatrix(context))
            g.append(p.CalcGravityGeneralizedForces(context))
        np.testing.assert_array_equal(M[1], M[0])
        np.testing.assert_array_equal(g[1], g[0])
        np.testing.assert_allclose(M[2], M[0], atol=1e-12)
        np.testing.assert_allclose(g[2], g[0], atol=1e-12)


def test_file_is_self_contained():
    root = ET.fromstring(URDF.read_text())
    assert not root.findall(".//mesh") and not root.findall(".//collision")
    assert all("package://" not in value for element in root.iter() for value in element.attrib.values())
    assert [link.get("name") for link in root.findall("link")] == LINKS + [FLANGE]
