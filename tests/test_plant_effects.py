"""Realistic plant effects: configs, masses, friction, saturation, delay and noise."""

import dataclasses

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from nsimp_drake.arms import iiwa14
from nsimp_drake.arms.model_file import add_iiwa, make_arm_model_plant
from nsimp_drake.plant.effects_config import (
    DelayConfig,
    FrictionConfig,
    MassPerturbationConfig,
    NoiseConfig,
    PlantEffectsConfig,
    TorqueLimitConfig,
)
from nsimp_drake.plant.effects_wiring import apply_plant_effects
from nsimp_drake.plant.joint_friction import JointFriction, friction_torque
from nsimp_drake.plant.mass_perturbation import (
    add_arm_with_perturbed_masses,
    link_mass_factor,
    perturb_link_masses,
)
from nsimp_drake.plant.measurement_noise import (
    NOISE_SOURCE_NAME,
    add_state_noise,
    seed_noise,
)
from nsimp_drake.plant.torque_saturation import count_saturated_steps

N = 7
H = 1e-3  # control period and plant time step [s]
Q_TEST = np.array([0.1, 0.6, -0.2, -1.4, 0.3, 1.1, 0.2])
IIWA_EFFORT = np.array([320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0])


# ----------------------------------------------------------------------------- helpers


class Probe(LeafSystem):
    """Samples its input `u` into its discrete state at every period, as a discrete plant would."""

    def __init__(self, size: int, period_s: float = H):
        super().__init__()
        self.DeclareVectorInputPort("u", size)
        state = self.DeclareDiscreteState(size)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._Update)
        self.DeclareStateOutputPort("held", state)

    def _Update(self, context, discrete_state) -> None:
        discrete_state.set_value(self.get_input_port(0).Eval(context))


def _discrete_iiwa(builder: DiagramBuilder, gravity: bool = True, mass_config=None):
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=H, use_sampled_output_ports=False), builder)
    plant.set_name("plant")
    if mass_config is None:
        add_iiwa(plant)
    else:
        add_arm_with_perturbed_masses(plant, mass_config)
    if not gravity:
        plant.mutable_gravity_field().set_gravity_vector(np.zeros(3))
    plant.Finalize()
    return plant


def _iiwa_friction(**changes) -> FrictionConfig:
    """Friction on, with the iiwa's estimates (what a scenario on the iiwa fills in)."""
    return dataclasses.replace(FrictionConfig(enabled=True, viscous=list(iiwa14.FRICTION_VISCOUS),
                                              coulomb=list(iiwa14.FRICTION_COULOMB)), **changes)


def _effects(**enabled) -> PlantEffectsConfig:
    """Nominal effects with the named ones switched on (value True) or replaced (a config);
    friction on means the iiwa's estimates."""
    effects = PlantEffectsConfig.nominal()
    effects.friction = _iiwa_friction(enabled=False)
    for name, value in enabled.items():
        if value is True:
            getattr(effects, name).enabled = True
        else:
            setattr(effects, name, value)
    return effects


def _run_open_loop(effects, command, duration_s, gravity=False, q0=None, v0=None,
                   generalized_force=None):
    """An iiwa driven by `command` (a vector or a System with one output) through the effects.

    Returns (logs, plant, handles, context) with logs of the true state, the measured state,
    the command, the applied torque and the probe (what a discrete system read from the
    measured state at each update).
    """
    builder = DiagramBuilder()
    plant = _discrete_iiwa(builder, gravity)
    if isinstance(command, LeafSystem):
        source = builder.AddNamedSystem("command", command)
    else:
        source = builder.AddNamedSystem("command", ConstantVectorSource(np.asarray(command, float)))
    probe = builder.AddNamedSystem("probe", Probe(2 * N))
    handles = apply_plant_effects(builder, plant, effects, probe.get_input_port(0),
                                  plant.get_state_output_port(), source.get_output_port(0), H)
    extra = builder.AddNamedSystem(
        "extra_force", ConstantVectorSource(np.zeros(N) if generalized_force is None
                                            else np.asarray(generalized_force, float)))
    builder.Connect(extra.get_output_port(), handles.generalized_force_input)
    ports = {"state": plant.get_state_output_port(), "measured": handles.measured_state,
             "commanded": source.get_output_port(0), "applied": handles.applied_tau,
             "probe": probe.get_output_port(0)}
    loggers = {name: LogVectorOutput(port, builder, H) for name, port in ports.items()}
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, Q_TEST if q0 is None else q0)
    if v0 is not None:
        plant.SetVelocities(plant_context, v0)
    seed_noise(diagram, context, effects.noise)
    simulator.Initialize()
    simulator.AdvanceTo(duration_s)
    logs = {name: logger.FindLog(context).data().T.copy() for name, logger in loggers.items()}
    logs["t"] = loggers["state"].FindLog(context).sample_times().copy()
    return logs, plant, handles, context


def _same_port(a, b) -> bool:
    return a.get_system() is b.get_system() and a.get_index() == b.get_index()


# ----------------------------------------------------------------------------- configs


def test_nominal_has_everything_off_and_realistic_everything_on():
    nominal, realistic = PlantEffectsConfig.nominal(), PlantEffectsConfig.realistic()
    names = [f.name for f in dataclasses.fields(PlantEffectsConfig)]
    assert names == ["mass_perturbation", "friction", "torque_limits", "delay", "noise"]
    assert all(not getattr(nominal, name).enabled for name in names)
    assert all(getattr(realistic, name).enabled for name in names)
    assert nominal == PlantEffectsConfig()
    assert nominal.enabled_effects() == [] and realistic.enabled_effects() == names
    nominal.validate(N)
    realistic.validate(N)
    assert realistic.delay.steps == 1
    assert realistic.mass_perturbation.fraction == pytest.approx(0.1)


def test_config_loads_from_yaml_with_defaults_kept():
    config = yaml_load_typed(schema=PlantEffectsConfig, data="""
friction: {enabled: true, smoothing_velocity: 0.05}
noise: {enabled: true, q_std_rad: 2.0e-5, seed: 9}
delay: {enabled: true, steps: 2}
""")
    assert config.friction.enabled and config.friction.smoothing_velocity == 0.05
    assert config.friction.viscous == FrictionConfig().viscous
    assert config.noise.q_std_rad == 2e-5 and config.noise.seed == 9
    assert config.noise.v_std_rad_s == NoiseConfig().v_std_rad_s
    assert config.delay.steps == 2 and not config.mass_perturbation.enabled
    config.validate(N)


@pytest.mark.parametrize("field_path, value, message", [
    ("mass_perturbation.fraction", 1.0, "mass_perturbation.fraction"),
    ("mass_perturbation.fraction", -0.1, "mass_perturbation.fraction"),
    ("mass_perturbation.seed", -1, "mass_perturbation.seed"),
    ("friction.viscous", [1.0] * 6, "friction.viscous"),
    ("friction.viscous", [1.0] * 6 + [float("nan")], r"friction.viscous\[6\]"),
    ("friction.coulomb", [1.0] * 3 + [-0.5] + [1.0] * 3, r"friction.coulomb\[3\]"),
    ("friction.smoothing_velocity", 0.0, "friction.smoothing_velocity"),
    ("delay.steps", 0, "delay.steps"),
    ("noise.q_std_rad", -1e-5, "noise.q_std_rad"),
    ("noise.v_std_rad_s", float("inf"), "noise.v_std_rad_s"),
    ("noise.seed", 2**32, "noise.seed"),
])
def test_validate_names_the_bad_field(field_path, value, message):
    config = PlantEffectsConfig.realistic()
    group, name = field_path.split(".")
    setattr(getattr(config, group), name, value)
    with pytest.raises(ValueError, match=f"plant_effects.{message}"):
        config.validate(N)


def test_sub_config_validate_raises_on_its_own():
    with pytest.raises(ValueError, match="delay.steps"):
        DelayConfig(enabled=True, steps=-2).validate()
    with pytest.raises(ValueError, match="mass_perturbation.fraction"):
        MassPerturbationConfig(fraction=1.5).validate()
    with pytest.raises(ValueError, match="torque_limits.enabled"):
        TorqueLimitConfig(enabled="yes").validate()


# ------------------------------------------------------------------------------ masses


def _masses(plant: MultibodyPlant) -> dict[str, float]:
    instance = plant.GetModelInstanceByName("iiwa14")
    return {plant.get_body(i).name(): plant.get_body(i).default_mass()
            for i in plant.GetBodyIndices(instance)}


def _perturbed_plant(config):
    plant = MultibodyPlant(0.0)
    _, factors = add_arm_with_perturbed_masses(plant, config)
    plant.Finalize()
    return plant, factors


def _mass_matrix(plant, q=Q_TEST, context=None):
    context = plant.CreateDefaultContext() if context is None else context
    plant.SetPositions(context, q)
    return plant.CalcMassMatrix(context)


def test_perturbed_masses_stay_within_fraction_and_scale_inertia_with_mass():
    nominal, _ = make_arm_model_plant([0.0, 0.0, 0.1])
    plant, factors = _perturbed_plant(MassPerturbationConfig(enabled=True, fraction=0.1, seed=3))
    assert sorted(factors) == [f"iiwa_link_{i}" for i in range(1, 8)]
    values = np.array(list(factors.values()))
    assert np.all((values >= 0.9) & (values <= 1.1))
    assert np.ptp(values) > 0.02  # really drawn, not all equal
    nominal_masses, masses = _masses(nominal), _masses(plant)
    assert masses["iiwa_link_0"] == nominal_masses["iiwa_link_0"]  # the welded base is left alone
    for name, factor in factors.items():
        assert masses[name] == pytest.approx(factor * nominal_masses[name], rel=1e-12)
        assert 0.9 <= masses[name] / nominal_masses[name] <= 1.1
        M0 = nominal.GetBodyByName(name).default_spatial_inertia()
        M1 = plant.GetBodyByName(name).default_spatial_inertia()
        np.testing.assert_allclose(M1.get_com(), M0.get_com(), atol=1e-15)
        np.testing.assert_allclose(M1.CalcRotationalInertia().CopyToFullMatrix3(),
                                   factor * M0.CalcRotationalInertia().CopyToFullMatrix3(), rtol=1e-12)
    # The simulated plant's dynamics differ from the controller's model, but not by more
    # than the factors allow (reflected rotor inertia is not scaled).
    B0, B1 = _mass_matrix(nominal), _mass_matrix(plant)
    assert np.abs(B1 - B0).max() > 1e-3
    assert np.abs(B1 - B0).max() <= 0.1 * np.abs(B0).max()


def test_same_seed_same_masses_other_seed_other_masses():
    a, fa = _perturbed_plant(MassPerturbationConfig(enabled=True, seed=5))
    b, fb = _perturbed_plant(MassPerturbationConfig(enabled=True, seed=5))
    c, fc = _perturbed_plant(MassPerturbationConfig(enabled=True, seed=6))
    assert fa == fb and _masses(a) == _masses(b)
    assert all(abs(fa[name] - fc[name]) > 1e-9 for name in fa)
    assert _masses(a) != _masses(c)
    assert link_mass_factor("iiwa_link_3", MassPerturbationConfig(enabled=True, seed=5)) == fa["iiwa_link_3"]


def test_disabled_perturbation_is_exactly_the_nominal_model():
    nominal = MultibodyPlant(0.0)
    add_iiwa(nominal)
    nominal.Finalize()
    plant, factors = _perturbed_plant(MassPerturbationConfig(enabled=False, seed=5))
    assert set(factors.values()) == {1.0}
    np.testing.assert_array_equal(_mass_matrix(plant), _mass_matrix(nominal))  # rotor inertia kept
    np.testing.assert_array_equal(plant.GetEffortUpperLimits(), IIWA_EFFORT)
    np.testing.assert_array_equal(plant.GetPositionUpperLimits(), nominal.GetPositionUpperLimits())


def test_context_perturbation_matches_the_parsed_one():
    config = MassPerturbationConfig(enabled=True, seed=11)
    parsed, parsed_factors = _perturbed_plant(config)
    nominal = MultibodyPlant(0.0)
    instance = add_iiwa(nominal)
    nominal.Finalize()
    context = nominal.CreateDefaultContext()
    factors = perturb_link_masses(nominal, config, instance, context)
    factors_again = perturb_link_masses(nominal, config, instance, context)  # does not compound
    assert factors == parsed_factors == factors_again
    np.testing.assert_allclose(_mass_matrix(nominal, context=context), _mass_matrix(parsed), atol=1e-13)


# ---------------------------------------------------------------------------- friction


def test_friction_torque_values_signs_and_smoothness():
    config = _iiwa_friction()
    f_v, f_c, v_s = np.array(config.viscous), np.array(config.coulomb), config.smoothing_velocity
    np.testing.assert_array_equal(friction_torque(np.zeros(N), config), np.zeros(N))
    v = np.array([1.0, -1.0, 0.5, -0.5, 2.0, -0.2, 0.3])
    tau = friction_torque(v, config)
    assert np.all(np.sign(tau) == -np.sign(v))  # opposes the motion
    np.testing.assert_allclose(tau, -(f_v * v + f_c * np.tanh(v / v_s)), rtol=1e-15)
    np.testing.assert_allclose(tau, -(f_v * v + f_c * np.sign(v)), rtol=1e-5)  # |v| >> v_s
    np.testing.assert_allclose(friction_torque(-v, config), -tau)  # odd
    # Smooth through zero: slope -(f_v + f_c / v_s), and no jump on a fine grid.
    dv = 1e-7
    slope = (friction_torque(np.full(N, dv), config) - friction_torque(np.full(N, -dv), config)) / (2 * dv)
    np.testing.assert_allclose(slope, -(f_v + f_c / v_s), rtol=1e-6)
    grid = np.linspace(-0.2, 0.2, 40001)[:, None] * np.ones(N)
    jumps = np.abs(np.diff(friction_torque(grid, config), axis=0)).max(axis=0)
    assert np.all(jumps <= (f_v + f_c / v_s) * (grid[1, 0] - grid[0, 0]) * 1.0001)
    with pytest.raises(ValueError, match="joints"):
        friction_torque(np.zeros(6), config)


def test_joint_friction_system_outputs_the_friction_of_the_velocity_half():
    config = _iiwa_friction()
    system = JointFriction(config, N)
    context = system.CreateDefaultContext()
    x = np.concatenate((np.full(N, 3.0), np.linspace(-0.1, 0.1, N)))
    system.GetInputPort("state").FixValue(context, x)
    np.testing.assert_allclose(system.GetOutputPort("generalized_force").Eval(context),
                               friction_torque(x[N:], config), rtol=1e-15)
    with pytest.raises(ValueError, match="friction.viscous"):
        JointFriction(config, 6)


def test_friction_acts_in_the_plant_and_dissipates_stably():
    v0 = np.full(N, 0.05)  # inside the tanh region, where the friction is stiffest
    friction_on = _effects(friction=True)
    logs, plant, handles, _ = _run_open_loop(friction_on, np.zeros(N), 0.5, gravity=False, v0=v0)
    free, *_ = _run_open_loop(PlantEffectsConfig.nominal(), np.zeros(N), 0.002, gravity=False, v0=v0)
    assert handles.friction_torque is not None
    # First step: the only difference from the frictionless arm is h B⁻¹ τ_f(v0).
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, Q_TEST)
    B = plant.CalcMassMatrix(context)
    dv = logs["state"][1, N:] - free["state"][1, N:]
    np.testing.assert_allclose(dv, H * np.linalg.solve(B, friction_torque(v0, friction_on.friction)),
                               rtol=0.02, atol=1e-7)
    # Kinetic energy never increases (explicit friction does not destabilize the step).
    energy = []
    for q, v in zip(logs["state"][:, :N], logs["state"][:, N:]):
        plant.SetPositions(context, q)
        energy.append(0.5 * v @ plant.CalcMassMatrix(context) @ v)
    energy = np.array(energy)
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])
    assert energy[-1] < 1e-3 * energy[0]
    # And it does not chatter: each joint's velocity changes sign at most a few times
    # (inertial coupling), not at every step as with a too-small smoothing velocity.
    sign_changes = np.count_nonzero(np.diff(np.sign(logs["state"][:, N:]), axis=0), axis=0)
    assert np.all(sign_changes <= 3), sign_changes


def test_friction_sums_with_the_other_generalized_force():
    push = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0])
    with_both, plant, *_ = _run_open_loop(_effects(friction=True), np.zeros(N), 0.002, gravity=False,
                                          generalized_force=push)
    push_only, *_ = _run_open_loop(PlantEffectsConfig.nominal(), np.zeros(N), 0.002, gravity=False,
                                   generalized_force=push)
    # At rest the friction is zero, so the first step is the push alone in both runs.
    np.testing.assert_allclose(with_both["state"][1], push_only["state"][1], atol=1e-12)
    assert with_both["state"][1, 2 * N - 1] > 0.0
    # Then friction (now nonzero, opposing the motion) slows joint 7 relative to the push alone.
    assert with_both["state"][2, 2 * N - 1] < push_only["state"][2, 2 * N - 1]


# -------------------------------------------------------------------------- saturation


def test_count_saturated_steps_on_a_synthetic_signal():
    limits = np.array([10.0, 5.0, 1.0])
    tau = np.array([
        [0.0, 0.0, 0.0],
        [10.0, -5.0, 1.0],     # exactly at the limits: not saturated
        [10.5, 0.0, 0.0],      # joint 0
        [-11.0, 6.0, 0.0],     # joints 0, 1
        [0.0, 0.0, -1.01],     # joint 2
        [0.0, 0.0, 0.0],
    ])
    per_joint, total = count_saturated_steps(tau, limits)
    np.testing.assert_array_equal(per_joint, [2, 1, 1])
    assert total == 3
    per_joint, total = count_saturated_steps(tau, (np.array([-20.0, -5.0, -2.0]), np.array([10.0, 5.0, 0.5])))
    np.testing.assert_array_equal(per_joint, [1, 1, 1])  # 10.5 > 10; 6 > 5; 1.0 > 0.5
    assert total == 3
    with pytest.raises(ValueError, match="columns"):
        count_saturated_steps(tau, np.ones(4))
    with pytest.raises(ValueError, match="steps, n"):
        count_saturated_steps(tau[0], limits)


def test_saturation_clamps_the_applied_torque_and_the_count_is_right():
    command = np.array([500.0, -500.0, 0.0, 0.0, 0.0, 100.0, -10.0])
    logs, _, handles, _ = _run_open_loop(_effects(torque_limits=True), command, 0.02, gravity=False)
    np.testing.assert_array_equal(handles.effort_limits, IIWA_EFFORT)
    np.testing.assert_allclose(logs["applied"], np.tile(np.clip(command, -IIWA_EFFORT, IIWA_EFFORT),
                                                        (len(logs["t"]), 1)))
    per_joint, total = count_saturated_steps(logs["commanded"], handles.effort_limits)
    steps = len(logs["t"])
    np.testing.assert_array_equal(per_joint, [steps, steps, 0, 0, 0, steps, 0])
    assert total == steps
    # The plant moves exactly as under the clamped command.
    clamped, *_ = _run_open_loop(_effects(torque_limits=True), np.clip(command, -IIWA_EFFORT, IIWA_EFFORT),
                                 0.02, gravity=False)
    np.testing.assert_allclose(logs["state"], clamped["state"], atol=1e-12)


def test_without_torque_limits_the_plant_applies_any_torque():
    # A discrete MultibodyPlant clamps at its effort limits by itself; with the effect off
    # those limits are removed, so 1000 N m on joint 7 does more than 40 N m.
    big, _, handles, _ = _run_open_loop(PlantEffectsConfig.nominal(), np.r_[np.zeros(6), 1000.0], 0.002,
                                        gravity=False)
    limit, *_ = _run_open_loop(PlantEffectsConfig.nominal(), np.r_[np.zeros(6), 40.0], 0.002, gravity=False)
    np.testing.assert_allclose(big["state"][1, -1], 25.0 * limit["state"][1, -1], rtol=1e-9)
    np.testing.assert_array_equal(handles.effort_limits, IIWA_EFFORT)  # still reported for counting
    assert count_saturated_steps(big["commanded"], handles.effort_limits)[1] == len(big["t"])


# ------------------------------------------------------------------------------- delay


def _torque_step(t_step: float = 0.0055, value: float = 5.0) -> TrajectorySource:
    samples = np.zeros((N, 3))
    samples[N - 1, 1:] = value
    return TrajectorySource(PiecewisePolynomial.ZeroOrderHold([0.0, t_step, 1.0], samples))


def _first_moving_step(logs) -> int:
    return int(np.flatnonzero(np.abs(logs["state"][:, 2 * N - 1]) > 0.0)[0])


@pytest.mark.parametrize("steps", [1, 2])
def test_delay_shows_a_torque_step_whole_periods_later(steps):
    undelayed, *_ = _run_open_loop(PlantEffectsConfig.nominal(), _torque_step(), 0.02, gravity=False)
    delayed, *_ = _run_open_loop(_effects(delay=DelayConfig(enabled=True, steps=steps)),
                                 _torque_step(), 0.02, gravity=False)
    # The command steps at the 6 ms sample; the plant's update at 6 ms uses it, so with no
    # delay joint 7 moves at the 7 ms sample, and `steps` samples later with the delay.
    first_command = int(np.flatnonzero(delayed["commanded"][:, N - 1] > 0.0)[0])
    assert delayed["t"][first_command] == pytest.approx(0.006)
    assert _first_moving_step(undelayed) == first_command + 1
    assert _first_moving_step(delayed) == first_command + 1 + steps
    # The applied torque log is the command shifted by `steps` periods (zeros first).
    np.testing.assert_array_equal(delayed["applied"][steps:], delayed["commanded"][:-steps])
    np.testing.assert_array_equal(delayed["applied"][:steps], 0.0)
    # The delayed motion is the undelayed one, `steps` periods later.
    np.testing.assert_allclose(delayed["state"][steps:], undelayed["state"][:-steps], atol=1e-15)


# ------------------------------------------------------------------------------- noise


def _noise_samples(config: NoiseConfig, steps: int = 3000, x=None, seed_it: bool = True):
    x = np.linspace(-1.0, 1.0, 2 * N) if x is None else x
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource(x))
    measured = add_state_noise(builder, source.get_output_port(), config, H)
    probe = builder.AddNamedSystem("probe", Probe(2 * N))
    builder.Connect(measured, probe.get_input_port(0))
    log_measured = LogVectorOutput(measured, builder, H)
    log_probe = LogVectorOutput(probe.get_output_port(0), builder, H)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    if seed_it:
        seed_noise(diagram, context, config)
    simulator.AdvanceTo((steps - 1) * H)
    measured_data = log_measured.FindLog(context).data().T
    probe_data = log_probe.FindLog(context).data().T
    return measured_data - x, measured_data, probe_data


def test_noise_has_the_configured_std_and_zero_mean():
    config = NoiseConfig(enabled=True, q_std_rad=1e-4, v_std_rad_s=3e-3, seed=4)
    noise, *_ = _noise_samples(config)
    noise = noise[1:]  # the hold starts at zero
    steps = noise.shape[0]
    std = config.std_vector(N)
    np.testing.assert_allclose(noise.std(axis=0), std, rtol=0.08)
    assert np.all(np.abs(noise.mean(axis=0)) < 4.0 * std / np.sqrt(steps))
    # White: successive samples (and different channels) are uncorrelated.
    z = noise / std
    assert abs(np.mean(z[1:] * z[:-1])) < 0.05
    assert np.abs(np.corrcoef(z.T) - np.eye(2 * N)).max() < 0.1


def test_noise_is_reproducible_with_its_seed_and_differs_with_another():
    config = NoiseConfig(enabled=True, seed=21)
    a, *_ = _noise_samples(config, steps=200)
    b, *_ = _noise_samples(config, steps=200)
    c, *_ = _noise_samples(dataclasses.replace(config, seed=22), steps=200)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a[1:] - c[1:]).min() > 0.0
    assert np.abs(a[1:]).min() > 0.0


def test_logged_noisy_state_is_what_a_discrete_update_reads():
    # The probe samples the measured state at each update, as the plant's update reads
    # the torque computed from it: the value logged at t_k must be the one used at t_k.
    _, measured, probe = _noise_samples(NoiseConfig(enabled=True, seed=3), steps=50)
    np.testing.assert_array_equal(probe[1:], measured[:-1])


def test_disabled_noise_adds_nothing_and_seeding_needs_a_source():
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource(np.zeros(2 * N)))
    port = source.get_output_port()
    assert add_state_noise(builder, port, NoiseConfig(enabled=False), H) is port
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    seed_noise(diagram, context, NoiseConfig(enabled=False))  # no-op
    with pytest.raises(ValueError, match=NOISE_SOURCE_NAME):
        seed_noise(diagram, context, NoiseConfig(enabled=True))


# ------------------------------------------------------------------------------ wiring


def test_nominal_wiring_is_a_plain_connection():
    builder = DiagramBuilder()
    plant = _discrete_iiwa(builder)
    command = builder.AddSystem(ConstantVectorSource(np.zeros(N)))
    probe = builder.AddSystem(Probe(2 * N))
    handles = apply_plant_effects(builder, plant, PlantEffectsConfig.nominal(), probe.get_input_port(0),
                                  plant.get_state_output_port(), command.get_output_port(), H)
    assert _same_port(handles.measured_state, plant.get_state_output_port())
    assert _same_port(handles.applied_tau, command.get_output_port())
    assert handles.generalized_force_input.get_system() is plant
    assert handles.generalized_force_input.get_index() == \
        plant.get_applied_generalized_force_input_port().get_index()
    assert handles.friction_torque is None and handles.noise_source is None
    assert np.all(np.isinf(plant.GetEffortUpperLimits()))  # the plant's own clamp is removed
    assert len(builder.GetSystems()) == 4  # scene graph, plant, command, probe: nothing added


def test_realistic_wiring_runs_and_feeds_noisy_state_to_the_controller():
    effects = PlantEffectsConfig.realistic()
    effects.friction = _iiwa_friction()
    # Hold the arm with its gravity torque (nominal model); friction, noise etc. on top.
    model, _ = make_arm_model_plant([0.0, 0.0, 0.1])
    context = model.CreateDefaultContext()
    model.SetPositions(context, Q_TEST)
    tau_g = -model.CalcGravityGeneralizedForces(context)
    logs, plant, handles, _ = _run_open_loop(effects, tau_g, 0.05, gravity=True)
    assert handles.friction_torque is not None and handles.noise_source is not None
    noise = logs["measured"] - logs["state"]
    assert np.all(noise[5:, :N].std(axis=0) > 0.3 * effects.noise.q_std_rad)
    assert np.all(noise[5:, :N].std(axis=0) < 3.0 * effects.noise.q_std_rad)
    assert np.all(noise[5:, N:].std(axis=0) > 0.3 * effects.noise.v_std_rad_s)
    np.testing.assert_array_equal(logs["probe"][1:], logs["measured"][:-1])
    np.testing.assert_array_equal(logs["applied"][1:], logs["commanded"][:-1])  # delayed, not clamped
    assert count_saturated_steps(logs["commanded"], handles.effort_limits)[1] == 0
    np.testing.assert_array_equal(plant.GetEffortUpperLimits(), IIWA_EFFORT)
    assert np.abs(logs["state"][-1, :N] - Q_TEST).max() < 0.05  # held, roughly
    with pytest.raises(ValueError, match="period_s"):
        builder = DiagramBuilder()
        plant = _discrete_iiwa(builder)
        command = builder.AddSystem(ConstantVectorSource(np.zeros(N)))
        probe = builder.AddSystem(Probe(2 * N))
        apply_plant_effects(builder, plant, effects, probe.get_input_port(0),
                            plant.get_state_output_port(), command.get_output_port(), 0.0)
