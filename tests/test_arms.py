"""The arm as a scenario choice: presets, any arm from its own model file, and the per-arm
defaults a scenario fills in from the arm.

The model-file tests write their own small arm, outside the repository: a 4-joint serial
arm (a yaw joint, then three pitch joints) with no transmissions, in URDF and SDF.
"""

import base64
import json
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant

from nsimp_drake.arms import iiwa14, panda
from nsimp_drake.arms.config import PRESETS, ArmModelFile, ArmPreset, load_arm
from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.arms.model_file import make_arm_model_plant
from nsimp_drake.cli import main
from nsimp_drake.controllers.configs import JointPidConfig, NullSpaceImpedanceConfig
from nsimp_drake.experiments.diagram import make_diagram
from nsimp_drake.experiments.scenario import Scenario, load_scenario
from nsimp_drake.plant.disturbances import ForcePulse
from nsimp_drake.plant.effects_config import MassPerturbationConfig
from nsimp_drake.plant.mass_perturbation import add_arm_with_perturbed_masses
from nsimp_drake.tasks.hold_pose import HoldPoseConfig
from nsimp_drake.validation import FieldError

# (name, parent, child, axis, offset of the joint in the parent [m], effort [N m]);
# link i's frame sits on joint i's axis; masses, COM offsets along z and lengths per link.
JOINTS = [("yaw", "base", "shoulder", "0 0 1", "0 0 0.1", 60.0),
          ("shoulder_pitch", "shoulder", "upper_arm", "0 1 0", "0 0 0.2", 80.0),
          ("elbow", "upper_arm", "forearm", "0 1 0", "0 0 0.4", 40.0),
          ("wrist", "forearm", "hand", "0 1 0", "0 0 0.35", 10.0)]
LINKS = {"base": (4.0, 0.05), "shoulder": (2.0, 0.1), "upper_arm": (3.0, 0.2),
         "forearm": (1.5, 0.17), "hand": (0.5, 0.05)}
LOWER = [-2.9, -2.0, -2.5, -2.5]
UPPER = [2.9, 2.0, 2.5, 2.5]
VELOCITY = [2.0, 2.0, 2.5, 3.0]
Q0 = [0.2, 0.5, 1.0, 0.9]


def _inertia(mass: float, com_z: float) -> tuple[float, float, float]:
    """Ixx, Iyy, Izz [kg m²] of a rod of length 2 com_z and radius 0.05 about its centre."""
    side = mass * (3 * 0.05**2 + (2 * com_z) ** 2) / 12.0
    return side, side, 0.5 * mass * 0.05**2


def urdf_text() -> str:
    links = []
    for name, (mass, com_z) in LINKS.items():
        ixx, iyy, izz = _inertia(mass, com_z)
        links.append(f'''  <link name="{name}">
    <inertial><origin xyz="0 0 {com_z}"/><mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>
    <visual><origin xyz="0 0 {com_z}"/><geometry><cylinder radius="0.05" length="{2 * com_z}"/></geometry></visual>
  </link>''')
    joints = [f'''  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
    <origin xyz="{offset}"/><axis xyz="{axis}"/>
    <limit lower="{LOWER[i]}" upper="{UPPER[i]}" velocity="{VELOCITY[i]}" effort="{effort}"/></joint>'''
              for i, (name, parent, child, axis, offset, effort) in enumerate(JOINTS)]
    flange = '''  <link name="flange"/>
  <joint name="flange_joint" type="fixed"><parent link="hand"/><child link="flange"/>
    <origin xyz="0 0 0.1"/></joint>'''
    return "<robot name=\"test_arm\">\n" + "\n".join(links + joints) + "\n" + flange + "\n</robot>\n"


def sdf_text() -> str:
    """The same arm in SDF (link poses in the model frame at q = 0)."""
    heights, z = {"base": 0.0}, 0.0
    for _, _, child, _, offset, _ in JOINTS:
        z += float(offset.split()[2])
        heights[child] = z
    links = []
    for name, (mass, com_z) in LINKS.items():
        ixx, iyy, izz = _inertia(mass, com_z)
        links.append(f'''<link name="{name}"><pose>0 0 {heights[name]} 0 0 0</pose>
      <inertial><pose>0 0 {com_z} 0 0 0</pose><mass>{mass}</mass><inertia><ixx>{ixx}</ixx>
      <ixy>0</ixy><ixz>0</ixz><iyy>{iyy}</iyy><iyz>0</iyz><izz>{izz}</izz></inertia></inertial></link>''')
    joints = [f'''<joint name="{name}" type="revolute"><parent>{parent}</parent><child>{child}</child>
      <axis><xyz>{axis}</xyz><limit><lower>{LOWER[i]}</lower><upper>{UPPER[i]}</upper>
      <effort>{effort}</effort><velocity>{VELOCITY[i]}</velocity></limit></axis></joint>'''
              for i, (name, parent, child, axis, _, effort) in enumerate(JOINTS)]
    flange = ('<frame name="flange" attached_to="hand"><pose relative_to="hand">0 0 0.1 0 0 0</pose>'
              '</frame>')
    return ('<?xml version="1.0"?>\n<sdf version="1.9"><model name="test_arm_sdf">'
            + "".join(links + joints) + flange + "</model></sdf>\n")


@pytest.fixture
def arm_urdf(tmp_path) -> Path:
    path = tmp_path / "arm" / "test_arm.urdf"
    path.parent.mkdir()
    path.write_text(urdf_text())
    return path


def model_file(path, **changes) -> ArmModelFile:
    fields = dict(model=str(path), base_frame="base", flange_frame="flange", elbow_body="forearm")
    return ArmModelFile(**{**fields, **changes})


# ------------------------------------------------------------------------------ presets
@pytest.mark.parametrize("name", list(PRESETS))
def test_presets_carry_their_data_and_the_files_limits(name):
    arm = load_arm(ArmPreset(name=name))
    module = {"iiwa14": iiwa14, "panda": panda}[name]
    assert arm.num_joints == module.NUM_JOINTS == 7
    arm.check_structure()
    plant, frame_E = make_arm_model_plant([0.0, 0.0, 0.1], arm=arm)
    limits = arm.limits
    np.testing.assert_array_equal(limits.position_lower, plant.GetPositionLowerLimits())
    np.testing.assert_array_equal(limits.velocity, plant.GetVelocityUpperLimits())
    np.testing.assert_array_equal(limits.effort, plant.GetEffortUpperLimits())
    q0 = arm.default_posture()
    np.testing.assert_array_equal(q0, module.DEFAULT_Q0)
    assert np.all(q0 > limits.position_lower + 0.3) and np.all(q0 < limits.position_upper - 0.3)
    sigma = np.linalg.svd(ArmDynamics(plant, frame_E).jacobian(q0), compute_uv=False)
    assert sigma[-1] > 0.1  # away from singularities
    assert plant.HasBodyNamed(arm.elbow_body) and all(map(plant.HasBodyNamed, arm.swivel_bodies()))
    assert len(arm.data.pid_kp) == len(arm.data.friction_coulomb) == 7
    assert load_arm(ArmPreset(name=name)) is arm  # cached


def test_panda_limits_are_the_datasheets():
    limits = load_arm(ArmPreset(name="panda")).limits
    np.testing.assert_array_equal(limits.effort, [87, 87, 87, 87, 12, 12, 12])
    np.testing.assert_array_equal(limits.velocity, [2.175] * 4 + [2.61] * 3)
    np.testing.assert_array_equal(limits.position_upper[3], -0.0698)


def test_unknown_preset_is_refused():
    with pytest.raises(FieldError, match=r"arm\.name must be one of 'iiwa14', 'panda', got 'ur5'"):
        load_arm(ArmPreset(name="ur5"))


# --------------------------------------------------------------- per-arm defaults
def test_scenario_defaults_come_from_the_chosen_arm():
    scenario = Scenario(arm=ArmPreset(name="panda"), trajectory=HoldPoseConfig(),
                        disturbances=[ForcePulse(name="hit"), ForcePulse(name="other", body="panda_link6")],
                        controller=JointPidConfig())
    scenario.plant_effects.friction.enabled = True
    resolved = scenario.resolved()
    assert resolved.q0 == list(panda.DEFAULT_Q0) and scenario.q0 == []  # a copy
    hit, other = resolved.disturbances
    assert (hit.body, hit.p_BoBq_B) == (panda.ELBOW_BODY, list(panda.ELBOW_PUSH_POINT))
    assert (other.body, other.p_BoBq_B) == ("panda_link6", [0.0, 0.0, 0.0])
    assert resolved.plant_effects.friction.coulomb == list(panda.FRICTION_COULOMB)
    assert resolved.controller.kp == list(panda.TUNED_PID_KP)
    assert resolved.resolved().controller.kd == list(panda.TUNED_PID_KD)  # idempotent
    iiwa = Scenario(controller=JointPidConfig()).resolved()
    assert iiwa.q0 == list(iiwa14.DEFAULT_Q0) and iiwa.controller.ki == list(iiwa14.TUNED_PID_KI)


def test_arm_without_the_data_asks_for_it(arm_urdf):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario = Scenario(arm=model_file(arm_urdf), controller=JointPidConfig())
        with pytest.raises(FieldError, match=r"controller\.kp must be given \(the arm 'test_arm' "
                                             r"has no tuned PID gains: run python -m"):
            scenario.resolved()
        scenario = Scenario(arm=model_file(arm_urdf))
        scenario.plant_effects.friction.enabled = True
        with pytest.raises(FieldError, match=r"plant_effects\.friction\.viscous .* no estimates"):
            scenario.resolved()
        scenario.arm = model_file(arm_urdf, friction_viscous=[0.1] * 4, friction_coulomb=[0.2] * 4)
        assert scenario.resolved().plant_effects.friction.coulomb == [0.2] * 4


# ------------------------------------------------------------------------ model files
def test_a_urdf_without_transmissions_gets_unit_gear_actuators_and_a_warning(arm_urdf):
    with pytest.warns(UserWarning, match=r"joints yaw, shoulder_pitch, elbow, wrist have no "
                                          r"transmission; each gets an actuator with unit gear"):
        arm = load_arm(model_file(arm_urdf))
    plant, _ = make_arm_model_plant([0.0, 0.0, 0.0], arm=arm)
    assert plant.num_actuators() == arm.num_joints == 4
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        assert actuator.default_gear_ratio() == 1.0 and actuator.default_rotor_inertia() == 0.0
    np.testing.assert_array_equal(arm.limits.effort, [60.0, 80.0, 40.0, 10.0])  # <limit effort>
    np.testing.assert_array_equal(arm.limits.velocity, VELOCITY)
    np.testing.assert_array_equal(arm.limits.position_lower, LOWER)
    np.testing.assert_allclose(arm.default_posture(), 0.0)  # mid-range
    assert arm.joint_names() == [j[0] for j in JOINTS]
    assert arm.swivel_bodies() == ("base", "forearm", "flange")  # the base and flange bodies


def test_model_file_limits_q0_and_friction_can_be_given(arm_urdf):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        arm = load_arm(model_file(arm_urdf, velocity_limits=[1.0, 1.1, 1.2, 1.3],
                                  effort_limits=[50.0, 50.0, 30.0, 5.0], q0=Q0,
                                  friction_viscous=[0.1] * 4, friction_coulomb=[0.3] * 4))
        plant, _ = make_arm_model_plant([0.0, 0.0, 0.0], arm=arm)
    np.testing.assert_array_equal(plant.GetVelocityUpperLimits(), [1.0, 1.1, 1.2, 1.3])
    np.testing.assert_array_equal(plant.GetEffortUpperLimits(), [50.0, 50.0, 30.0, 5.0])
    np.testing.assert_array_equal(arm.limits.effort, [50.0, 50.0, 30.0, 5.0])
    np.testing.assert_array_equal(arm.default_posture(), Q0)
    assert arm.data.friction_coulomb == (0.3,) * 4


@pytest.mark.parametrize("changes, message", [
    (dict(model="no/such/arm.urdf"), r"arm\.model must be an existing \.urdf or \.sdf file"),
    (dict(model="package://nobody/arm.urdf"), r"arm\.model must be an existing"),
    (dict(base_frame="plinth"), r"arm\.base_frame must be a frame of .*, got 'plinth'"),
    (dict(flange_frame="tool"), r"arm\.flange_frame must be a frame of .*, got 'tool'"),
    (dict(elbow_body=""), r"arm\.elbow_body must be a body of"),
    (dict(velocity_limits=[1.0, 1.0]), r"arm\.velocity_limits must be a list of 4 finite numbers > 0"),
    (dict(effort_limits=[1.0, 1.0, -1.0, 1.0]), r"arm\.effort_limits\[2\] must be a number > 0"),
    (dict(q0=[0.0, 0.0, 3.0, 0.0]), r"arm\.q0\[2\] must be a number in \[-2\.5, 2\.5\] \[rad\], got 3\.0"),
    (dict(friction_viscous=[0.1] * 4), r"arm\.friction_coulomb must be given together"),
    (dict(elbow_push_point=[0.0, 0.1]), r"arm\.elbow_push_point must be a list of 3"),
])
def test_bad_model_file_fields_are_refused_by_name(arm_urdf, changes, message):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(FieldError, match=message):
            load_arm(model_file(arm_urdf, **changes))


def test_an_unconnected_link_is_not_an_arm(tmp_path):
    path = tmp_path / "loose.urdf"
    path.write_text(urdf_text().replace("</robot>", '<link name="loose"><inertial><mass value="1"/>'
                                        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" '
                                        'izz="0.01"/></inertial></link></robot>'))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(FieldError, match=r"arm\.model must be a fixed-base arm of one-degree"):
            load_arm(model_file(path))


def test_sdf_arm_and_package_url(tmp_path, arm_urdf):
    sdf = tmp_path / "arm" / "test_arm.sdf"
    sdf.write_text(sdf_text())
    (tmp_path / "arm" / "package.xml").write_text(
        '<?xml version="1.0"?><package format="2"><name>my_arms</name><version>0.0.1</version>'
        "<description>test</description><maintainer email='a@b.c'>a</maintainer>"
        "<license>BSD</license></package>")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        urdf_arm = load_arm(model_file(arm_urdf, q0=Q0))
        sdf_arm = load_arm(model_file(sdf, q0=Q0))
        url_arm = load_arm(model_file("package://my_arms/test_arm.urdf", q0=Q0,
                                      package_xml=str(tmp_path / "arm" / "package.xml")))
    np.testing.assert_array_equal(sdf_arm.limits.effort, urdf_arm.limits.effort)  # SDF actuators
    models = [ArmDynamics(*make_arm_model_plant([0.0, 0.0, 0.0], arm=arm))
              for arm in (urdf_arm, sdf_arm, url_arm)]
    for dynamics in models[1:]:
        np.testing.assert_allclose(dynamics.mass_matrix(np.array(Q0)), models[0].mass_matrix(np.array(Q0)),
                                   atol=1e-12)
        np.testing.assert_allclose(dynamics.pose(np.array(Q0)).GetAsMatrix4(),
                                   models[0].pose(np.array(Q0)).GetAsMatrix4(), atol=1e-12)
    # The mass perturbation re-reads either format with the moving links scaled.
    for arm in (urdf_arm, sdf_arm):
        plant = MultibodyPlant(0.0)
        _, factors = add_arm_with_perturbed_masses(plant, MassPerturbationConfig(enabled=True, seed=3),
                                                   arm=arm)
        plant.Finalize()
        assert sorted(factors) == sorted(set(LINKS) - {"base"})
        for name, factor in factors.items():
            assert plant.GetBodyByName(name).default_mass() == pytest.approx(factor * LINKS[name][0])
            assert factor != 1.0


def test_a_relative_model_path_is_relative_to_the_scenario_file(tmp_path, arm_urdf):
    path = tmp_path / "scenarios" / "run.yaml"
    path.parent.mkdir()
    # A valid scenario (a 4-joint arm takes a position-only task): loading also validates it.
    path.write_text("arm: !ArmModelFile {model: ../arm/test_arm.urdf, base_frame: base, "
                    "flange_frame: flange, elbow_body: forearm}\n"
                    "controller: !NullSpaceImpedanceConfig {task_dimension: 3}\n")
    assert Path(load_scenario(path).arm.model) == arm_urdf.resolve()


# ----------------------------------------------------------- a run on a model file
def test_a_position_only_scenario_runs_on_an_arm_from_its_own_urdf(tmp_path, arm_urdf, capsys):
    """The CLI end to end (metrics, log, plots, replay) on the 4-joint arm with m = 3 (r = 1):
    the hand's position tracks, its orientation is free, and metrics.json says how far it
    turned instead of a zero orientation error."""
    scenario_path = tmp_path / "four_joints.yaml"
    scenario_path.write_text(f"""
name: four_joints
duration_s: 1.6
metrics_start_s: 0.2
arm: !ArmModelFile
  model: {arm_urdf.relative_to(tmp_path)}
  base_frame: base
  flange_frame: flange
  elbow_body: forearm
  q0: {Q0}
p_FE_F: [0.0, 0.0, 0.05]
controller: !NullSpaceImpedanceConfig {{task_dimension: 3}}
trajectory: !WaypointTrajectoryConfig
  waypoints: [{{position_offset_W: [0.06, 0.05, -0.04]}}]
  segment_duration_s: 0.6
  start_hold_s: 0.2
  laps: 1
disturbances:
  - !ForcePulse {{name: hit, force_W: [10.0, 0.0, 5.0], start_s: 0.5, duration_s: 0.05}}
""")
    out = tmp_path / "out"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["run", str(scenario_path), "--out", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "completed"
    assert metrics["peak_position_error_m"] < 1e-3
    assert metrics["rms_orientation_error_rad"] is None
    from nsimp_drake.experiments.run_log import RunLog

    log = RunLog.load_npz(out / "log.npz")
    assert (log.n, log.m, log.r) == (4, 3, 1)
    # The drift, recomputed from the logged joints: the angle E turned from its start.
    scenario = load_scenario(scenario_path)
    dynamics = ArmDynamics(*make_arm_model_plant([0.0, 0.0, 0.05], arm=scenario.load_arm()))
    R0 = dynamics.pose(log.q[0]).rotation()
    turned = [R0.inverse().multiply(dynamics.pose(q).rotation()).ToAngleAxis().angle() for q in log.q]
    assert max(turned) > 0.02  # the hand really turns
    assert metrics["orientation_drift_rad"] == pytest.approx(max(turned), abs=1e-9)
    assert metrics["max_joint_speed_fraction"] < 1.0 and metrics["min_joint_limit_margin_rad"] > 0.0
    assert (out / "recording.html").stat().st_size > 100_000
    # The replay shows the drift: a target sphere, and the hand's triad beside its start one
    # (the scene's strings are plain bytes inside the base64 msgpack payloads).
    blob = b"\n".join(base64.b64decode(b64) for b64 in re.findall(
        r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", (out / "recording.html").read_text()))
    for path in ("/nsimp/target", "/nsimp/hand/x", "/nsimp/hand_start/z", "/nsimp/arm/test_arm/forearm"):
        assert path.encode() in blob, path


def test_the_diagram_refuses_a_controller_that_does_not_fit_the_arm(arm_urdf):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario = Scenario(arm=model_file(arm_urdf, q0=Q0), trajectory=HoldPoseConfig(),
                            controller=NullSpaceImpedanceConfig(task_dimension=6))
        with pytest.raises(ValueError, match=r"controller\.task_dimension must be less than the arm's 4 joints"):
            make_diagram(scenario)  # 6 > 4 joints: no null space
