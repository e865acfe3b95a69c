"""Realistic plant effects: the options, and the plain functions behind them.

Each effect makes the SIMULATED plant (or what the controller sees of it) depart from
the ideal the controller's model assumes. All are off in `PlantEffectsConfig.nominal()`
(which equals the defaults) and all on in `PlantEffectsConfig.realistic()`. How each is
inserted into a diagram: `effects_wiring`; the mass perturbation: `mass_perturbation`.

- `mass_perturbation`: each link of the simulated arm has its mass, and its rotational
  inertia with it, scaled by a factor drawn uniformly in [1 − fraction, 1 + fraction]
  from a fixed seed. The controller's model keeps the nominal masses. (The payload
  mismatch is configured elsewhere: `scenario.plant.payload` against
  `scenario.controller.model_payload`.)
- `friction`: viscous plus smoothed Coulomb joint friction in the plant,
  τ_f = −(f_v q̇ + f_c tanh(q̇ / v_s)) per joint (see `joint_friction.friction_torque`).
- `torque_limits`: the commanded torque is saturated at the model's effort limits
  (the arm's, from its model file) before it reaches the plant.
- `delay`: the torque reaches the plant `steps` control periods after it was computed.
- `noise`: seeded Gaussian noise on the measured q and q̇ that the controller reads.

Friction numbers (`FrictionConfig` defaults)
--------------------------------------------
Empty lists mean the arm's own estimates (`arms.<arm>.FRICTION_VISCOUS` and
`FRICTION_COULOMB`, filled in by `Scenario.resolved`); an arm without estimates needs
them given here when friction is on. The project's estimates are OUR ESTIMATES of the
published order of magnitude for harmonic-drive lightweight arms (joint-side Coulomb
friction of the order of 1 N m, about 0.5–1.5 % of the rated torque, and viscous
coefficients from about 0.1 to a few N m s/rad), not identified values.
The tanh smoothing velocity v_s = 0.03 rad/s (≈ 1.7 deg/s) keeps the friction smooth.
The plant takes applied generalized forces explicitly, so the friction's slope at rest,
f_v + f_c / v_s, must stay well below I_j / h (I_j the joint's inertia, h the time
step): each arm's estimates keep h (f_v + f_c / v_s) / I_j ≤ 0.33 on every axis, with
the model's reflected rotor inertias (a lower bound of each joint's inertia) and
h = 1 ms, so friction cannot make the step unstable or chatter.

Noise numbers (`NoiseConfig` defaults)
--------------------------------------
Also estimates. A torque-controlled lightweight arm measures joint positions through
motor-side encoders behind a 100–160:1 harmonic drive: the quantization at the joint is of
the order of 1e-6–1e-5 rad, well under the ~1e-4 rad such arms' repeatability implies. We
take a white-noise std of q_std = 1e-5 rad. Torque interfaces such as KUKA's FRI report no
measured velocity: q̇ comes from differentiating q. A
one-step difference of that noise at 1 ms would have a std of √2 · 1e-5 / 1e-3 ≈
1.4e-2 rad/s; a differentiation over ~7 ms (a typical filter) brings it to ≈ 2e-3 rad/s,
our v_std. The q and q̇ noises are drawn independently (a simplification: in a real
arm they are correlated).
"""

# No `from __future__ import annotations`: pydrake's yaml_load_typed needs real annotations.
from dataclasses import dataclass, field

import numpy as np

from nsimp_drake.validation import (
    check_flag,
    check_integer,
    check_number,
    check_vector,
    field_path,
)

SEED_LIMIT = 2**32
"""Seeds are handed to Drake's RandomGenerator, a 32-bit mt19937: integers in [0, 2**32)."""


def check_seed(path: str, seed: int) -> int:
    """`seed` if it is an integer in [0, 2**32); else FieldError."""
    return check_integer(path, seed, 0, SEED_LIMIT, high_open=True)


@dataclass
class MassPerturbationConfig:
    """Scales each link's mass and rotational inertia of the simulated plant by a seeded factor."""

    # Apply the perturbation to the simulated plant.
    enabled: bool = False
    # Half-width of the uniform factor range [1 − fraction, 1 + fraction] [-], in [0, 1).
    fraction: float = 0.1
    # Seed of the factors [-], an integer in [0, 2**32).
    seed: int = 0

    def validate(self, prefix: str = "mass_perturbation") -> None:
        """Raises FieldError naming the field and its allowed range."""
        check_flag(field_path(prefix, "enabled"), self.enabled)
        check_number(field_path(prefix, "fraction"), self.fraction, 0.0, 1.0, high_open=True)
        check_seed(field_path(prefix, "seed"), self.seed)


@dataclass
class FrictionConfig:
    """Viscous and smoothed Coulomb joint friction of the plant, τ_f = −(f_v q̇ + f_c tanh(q̇/v_s))."""

    # Add the friction to the simulated plant.
    enabled: bool = False
    # Viscous coefficients f_v, one per joint [N m s/rad], each >= 0; empty means the arm's
    # estimates (module docstring).
    viscous: list[float] = field(default_factory=list)
    # Coulomb levels f_c, one per joint [N m], each >= 0; empty means the arm's estimates.
    coulomb: list[float] = field(default_factory=list)
    # Smoothing velocity v_s of tanh(q̇ / v_s) [rad/s], > 0.
    smoothing_velocity: float = 0.03

    def validate(self, num_joints: int, prefix: str = "friction") -> None:
        """Raises FieldError naming the field and its allowed range (an empty list is allowed:
        it stands for the arm's estimates, which `Scenario.resolved` fills in)."""
        check_flag(field_path(prefix, "enabled"), self.enabled)
        for name, unit in (("viscous", "N m s/rad"), ("coulomb", "N m")):
            if getattr(self, name):
                check_vector(field_path(prefix, name), getattr(self, name), num_joints, 0.0,
                             unit=unit)
        check_number(field_path(prefix, "smoothing_velocity"), self.smoothing_velocity, 0.0,
                     low_open=True, unit="rad/s")


@dataclass
class TorqueLimitConfig:
    """Saturates the commanded torque at the model's effort limits (URDF `<limit effort>`)."""

    # Saturate (and count); when off, the plant applies any torque (its own limits are removed).
    enabled: bool = False

    def validate(self, prefix: str = "torque_limits") -> None:
        """Raises FieldError unless `enabled` is true or false."""
        check_flag(field_path(prefix, "enabled"), self.enabled)


@dataclass
class DelayConfig:
    """Delays the torque between the controller and the plant by whole control periods."""

    # Delay the torque.
    enabled: bool = False
    # Delay in control periods [-], an integer >= 1.
    steps: int = 1

    def validate(self, prefix: str = "delay") -> None:
        """Raises FieldError naming the field and its allowed range."""
        check_flag(field_path(prefix, "enabled"), self.enabled)
        check_integer(field_path(prefix, "steps"), self.steps, 1, unit="control periods")


@dataclass
class NoiseConfig:
    """Seeded white Gaussian noise on the measured [q; q̇], drawn once per control period."""

    # Add the noise to the state the controller reads.
    enabled: bool = False
    # Standard deviation of the position noise [rad], >= 0 (estimate: module docstring).
    q_std_rad: float = 1e-5
    # Standard deviation of the velocity noise [rad/s], >= 0 (estimate: module docstring).
    v_std_rad_s: float = 2e-3
    # Seed of the noise [-], an integer in [0, 2**32).
    seed: int = 1

    def validate(self, prefix: str = "noise") -> None:
        """Raises FieldError naming the field and its allowed range."""
        check_flag(field_path(prefix, "enabled"), self.enabled)
        check_number(field_path(prefix, "q_std_rad"), self.q_std_rad, 0.0, unit="rad")
        check_number(field_path(prefix, "v_std_rad_s"), self.v_std_rad_s, 0.0, unit="rad/s")
        check_seed(field_path(prefix, "seed"), self.seed)

    def std_vector(self, num_joints: int) -> np.ndarray:
        """The per-entry std of the noise on [q; q̇] (2n) [rad, rad/s]."""
        return np.concatenate((np.full(num_joints, float(self.q_std_rad)),
                               np.full(num_joints, float(self.v_std_rad_s))))


@dataclass
class PlantEffectsConfig:
    """Every realistic plant effect; the defaults (all off) are the `nominal` condition."""

    # ±fraction on the simulated links' masses and inertias.
    mass_perturbation: MassPerturbationConfig = field(default_factory=MassPerturbationConfig)
    # Joint friction in the simulated plant.
    friction: FrictionConfig = field(default_factory=FrictionConfig)
    # Torque saturation at the effort limits.
    torque_limits: TorqueLimitConfig = field(default_factory=TorqueLimitConfig)
    # Torque delay of whole control periods.
    delay: DelayConfig = field(default_factory=DelayConfig)
    # Noise on the measured joint state.
    noise: NoiseConfig = field(default_factory=NoiseConfig)

    @classmethod
    def nominal(cls) -> "PlantEffectsConfig":
        """Every effect off: the plant is exactly what the controller's model says (bar the payload)."""
        return cls()

    @classmethod
    def realistic(cls) -> "PlantEffectsConfig":
        """Every effect on, with the default numbers of each sub-config."""
        return cls(
            mass_perturbation=MassPerturbationConfig(enabled=True),
            friction=FrictionConfig(enabled=True),
            torque_limits=TorqueLimitConfig(enabled=True),
            delay=DelayConfig(enabled=True),
            noise=NoiseConfig(enabled=True),
        )

    def enabled_effects(self) -> list[str]:
        """Names of the effects that are on, in field order."""
        return [name for name in ("mass_perturbation", "friction", "torque_limits", "delay", "noise")
                if getattr(self, name).enabled]

    def validate(self, num_joints: int, prefix: str = "plant_effects") -> None:
        """Raises FieldError naming the (prefixed) field and its allowed range."""
        self.mass_perturbation.validate(f"{prefix}.mass_perturbation")
        self.friction.validate(num_joints, f"{prefix}.friction")
        self.torque_limits.validate(f"{prefix}.torque_limits")
        self.delay.validate(f"{prefix}.delay")
        self.noise.validate(f"{prefix}.noise")
