"""The seeded mass perturbation of the simulated plant (`MassPerturbationConfig`).

A `RigidBody`'s default inertia cannot be changed once the body exists (pydrake has
no setter for it), and setting it in a context only changes that one context. So the
perturbation is applied where the model is parsed: `add_arm_with_perturbed_masses`
parses the arm's model file with every moving link's mass and inertia scaled.
The plant's *default* inertias are then the perturbed ones, so every context made from
it (the simulator's, and the private context of an `ArmDynamics` built on a copy of
the plant) agrees with no further step. Use it in place of `Arm.add_to` for the
simulated plant AND for its standalone copy (`experiments.diagram.add_simulated_arm` serves both),
never for the controller's model. `perturb_link_masses` applies the same factors to
one context of an already finalized plant instead (same factors, same bodies), for
code that cannot re-parse.

The factor of a link depends only on (seed, link name), not on the order in which
links are visited or on what else is in the plant.
"""

from __future__ import annotations

import zlib

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex, SpatialInertia

from nsimp_drake.arms.arm import Arm
from nsimp_drake.arms.config import default_arm
from nsimp_drake.arms.parsing import moving_links
from nsimp_drake.plant.effects_config import MassPerturbationConfig

__all__ = ["add_arm_with_perturbed_masses", "link_mass_factor", "perturb_link_masses"]


def link_mass_factor(link_name: str, config: MassPerturbationConfig) -> float:
    """The seeded scale factor of one link, uniform in [1 − fraction, 1 + fraction].

    It depends only on (config.seed, link_name), so it is the same whatever order links
    are visited in. Returns 1.0 when the perturbation is disabled.
    """
    config.validate()
    if not config.enabled:
        return 1.0
    rng = np.random.default_rng([int(config.seed), zlib.crc32(link_name.encode("utf-8"))])
    return float(rng.uniform(1.0 - config.fraction, 1.0 + config.fraction))


def add_arm_with_perturbed_masses(
    plant: MultibodyPlant, config: MassPerturbationConfig, X_WBase: RigidTransform | None = None,
    *, arm: Arm | None = None,
) -> tuple[ModelInstanceIndex, dict[str, float]]:
    """Adds the arm (None: the default arm) to an unfinalized `plant`, its links' masses perturbed.

    Same model as `Arm.add_to` (kinematics, limits, rotor inertias, the base welded to the
    world at `X_WBase`), except that, when `config.enabled`, each moving link's mass and
    inertia are multiplied by `link_mass_factor(link, config)`; the centres of mass stay
    put. The base link is welded to the world and is not perturbed. Returns the model
    instance and {link name: factor}. With `config.enabled` false, the factors are all 1 and
    the model is the nominal one, parsed from the file as is.
    """
    config.validate()
    arm = arm or default_arm()
    if not config.enabled:
        instance, _ = arm.add_to(plant, X_WBase)
        return instance, {name: 1.0 for name in moving_links(arm.path)}
    return arm.add_to(plant, X_WBase, link_mass_factor=lambda name: link_mass_factor(name, config))


def perturb_link_masses(plant: MultibodyPlant, config: MassPerturbationConfig,
                        model_instance: ModelInstanceIndex, context,
                        exclude: tuple[str, ...] = ("payload",)) -> dict[str, float]:
    """Sets the perturbed inertias of `model_instance`'s links in one `context` of a finalized plant.

    The alternative to `add_arm_with_perturbed_masses` when the plant cannot be
    re-parsed: the same factors on the same bodies (those of `model_instance` with a
    positive default mass, not welded to the world, not named in `exclude`), but only
    `context` (the plant's own context, e.g. `plant.GetMyMutableContextFromRoot(root)`)
    sees them: every other context, including an `ArmDynamics`' private one, keeps the
    nominal masses. Each body's inertia is set from its DEFAULT inertia, so calling this
    twice does not compound. Returns {body name: factor}.
    """
    config.validate()
    if not plant.is_finalized():
        raise ValueError("perturb_link_masses needs a finalized plant (it sets context parameters)")
    welded = {body.index() for body in plant.GetBodiesWeldedTo(plant.world_body())}
    factors: dict[str, float] = {}
    for index in plant.GetBodyIndices(model_instance):
        body = plant.get_body(index)
        if index in welded or body.name() in exclude or body.default_mass() <= 0.0:
            continue
        factor = link_mass_factor(body.name(), config)
        M_BBo_B = body.default_spatial_inertia()
        body.SetSpatialInertiaInBodyFrame(
            context, SpatialInertia(factor * M_BBo_B.get_mass(), M_BBo_B.get_com(),
                                    M_BBo_B.get_unit_inertia()))
        factors[body.name()] = factor
    return factors


