"""Random collisions on the surface of an arm's links, each drawn from one seed.

A draw picks a link (uniformly among the candidates), a point on the surface of its
visual geometry (uniform by area over the link's primitives: spheres, cylinders and
boxes, rejecting points that lie inside another primitive of the same link), a push
direction within `cone_deg` of the inward normal there (uniform over that spherical
cap), a magnitude, a duration and a start time (uniform in their ranges). The force of
a `ForcePulse` is held constant in W, so its direction is expressed in W with the
link's pose at the run's start posture q0: for a run that tracks a path the link has
turned a little by the time of the hit, and the force is then a little off the normal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Box, Cylinder, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import DiagramBuilder

from nsimp_drake.experiments.diagram import add_simulated_arm
from nsimp_drake.experiments.scenario import Scenario
from nsimp_drake.plant.disturbances import ForcePulse
from nsimp_drake.validation import FieldError

__all__ = ["LinkSurface", "draw_force_pulse", "link_surfaces", "sample_surface_point"]

_SURFACE_PROBE_M = 1e-4  # how far outside a surface point is probed for other primitives


@dataclass(frozen=True)
class _Primitive:
    shape: object  # pydrake Sphere, Cylinder or Box
    X_BG: RigidTransform  # its pose in the link frame B
    area: float  # [m²]


@dataclass(frozen=True)
class LinkSurface:
    """The visual surface of one link, and the link's pose at the start posture."""

    body: str
    primitives: tuple[_Primitive, ...]
    X_WB0: RigidTransform  # the link's pose at q0


def _area(shape) -> float | None:
    if isinstance(shape, Sphere):
        return 4.0 * np.pi * shape.radius() ** 2
    if isinstance(shape, Cylinder):
        r, length = shape.radius(), shape.length()
        return 2.0 * np.pi * r * length + 2.0 * np.pi * r * r
    if isinstance(shape, Box):
        w, d, h = shape.width(), shape.depth(), shape.height()
        return 2.0 * (w * d + w * h + d * h)
    return None


def link_surfaces(scenario: Scenario, bodies: list[str] | None = None) -> list[LinkSurface]:
    """The surfaces of the simulated arm's links that can be hit.

    `bodies` names them; empty or None means every moving link with visual geometry.
    Raises FieldError naming `runs.bodies` for a name that is not such a link.
    """
    scenario = scenario.resolved()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.0), builder)
    add_simulated_arm(plant, scenario)
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, np.asarray(scenario.q0, float))
    welded = {body.index() for body in plant.GetBodiesWeldedTo(plant.world_body())}
    surfaces = {}
    for index in range(plant.num_bodies()):
        body = plant.get_body(BodyIndex(index))
        if body.index() in welded:
            continue
        primitives = []
        for geometry in plant.GetVisualGeometriesForBody(body):
            shape = inspector.GetShape(geometry)
            area = _area(shape)
            if area:
                primitives.append(_Primitive(shape, inspector.GetPoseInFrame(geometry), area))
        if primitives:
            surfaces[body.name()] = LinkSurface(body.name(), tuple(primitives),
                                                plant.EvalBodyPoseInWorld(context, body))
    for name in bodies or []:
        if name not in surfaces:
            raise FieldError("runs.bodies", f"moving links with visual geometry, one of "
                             f"{sorted(surfaces)}", name)
    return [surfaces[name] for name in bodies] if bodies else list(surfaces.values())


def _on_primitive(shape, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(point, outward unit normal) uniform by area on the primitive, in its frame G."""
    if isinstance(shape, Sphere):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        return shape.radius() * n, n
    if isinstance(shape, Cylinder):
        r, length = shape.radius(), shape.length()
        side = 2.0 * np.pi * r * length
        if rng.uniform() * (side + 2.0 * np.pi * r * r) < side:
            angle = rng.uniform(0.0, 2.0 * np.pi)
            n = np.array([np.cos(angle), np.sin(angle), 0.0])
            return np.array([r * n[0], r * n[1], rng.uniform(-0.5, 0.5) * length]), n
        sign = 1.0 if rng.uniform() < 0.5 else -1.0
        radius, angle = r * np.sqrt(rng.uniform()), rng.uniform(0.0, 2.0 * np.pi)
        return (np.array([radius * np.cos(angle), radius * np.sin(angle), 0.5 * sign * length]),
                np.array([0.0, 0.0, sign]))
    half = 0.5 * np.array([shape.width(), shape.depth(), shape.height()])
    faces = np.array([half[1] * half[2], half[0] * half[2], half[0] * half[1]])
    axis = int(rng.choice(3, p=faces / faces.sum()))
    sign = 1.0 if rng.uniform() < 0.5 else -1.0
    point = rng.uniform(-half, half)
    point[axis] = sign * half[axis]
    n = np.zeros(3)
    n[axis] = sign
    return point, n


def _inside(shape, X_BG: RigidTransform, p_B: np.ndarray, margin: float = 1e-6) -> bool:
    p = X_BG.inverse() @ p_B
    if isinstance(shape, Sphere):
        return np.linalg.norm(p) < shape.radius() - margin
    if isinstance(shape, Cylinder):
        return (np.hypot(p[0], p[1]) < shape.radius() - margin
                and abs(p[2]) < 0.5 * shape.length() - margin)
    half = 0.5 * np.array([shape.width(), shape.depth(), shape.height()])
    return bool(np.all(np.abs(p) < half - margin))


def sample_surface_point(surface: LinkSurface, rng: np.random.Generator, tries: int = 100
                         ) -> tuple[np.ndarray, np.ndarray]:
    """(p_BoBq_B [m], outward unit normal n_B) on the link's outer surface, uniform by area.

    Points of a primitive that lie inside another primitive of the link, or on a face
    covered by one, are drawn again.
    """
    areas = np.array([p.area for p in surface.primitives])
    for _ in range(tries):
        primitive = surface.primitives[int(rng.choice(len(areas), p=areas / areas.sum()))]
        p_G, n_G = _on_primitive(primitive.shape, rng)
        p_B, n_B = primitive.X_BG @ p_G, primitive.X_BG.rotation() @ n_G
        # On the outer surface: neither the point nor the space just outside it lies in
        # another primitive (a joint ring's face against the next segment is inner).
        outside = p_B + _SURFACE_PROBE_M * n_B
        if not any(_inside(other.shape, other.X_BG, point) for other in surface.primitives
                   if other is not primitive for point in (p_B, outside)):
            return p_B, n_B
    raise ValueError(f"found no point on the outer surface of {surface.body} in {tries} tries")


def _in_cone(axis: np.ndarray, cone_rad: float, rng: np.random.Generator) -> np.ndarray:
    """A unit vector uniform over the spherical cap of half-angle `cone_rad` about `axis`."""
    cos_angle = rng.uniform(np.cos(cone_rad), 1.0)
    sin_angle = np.sqrt(max(0.0, 1.0 - cos_angle**2))
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    azimuth = rng.uniform(0.0, 2.0 * np.pi)
    return cos_angle * axis + sin_angle * (np.cos(azimuth) * u + np.sin(azimuth) * v)


def draw_force_pulse(surfaces: list[LinkSurface], rng: np.random.Generator, *,
                     force_N: tuple[float, float], duration_s: tuple[float, float],
                     start_s: tuple[float, float], cone_deg: float,
                     name: str = "collision") -> ForcePulse:
    """One random collision (module docstring) as a ForcePulse with the force in W [N]."""
    surface = surfaces[int(rng.integers(len(surfaces)))]
    p_B, n_B = sample_surface_point(surface, rng)
    direction_B = _in_cone(-n_B, np.radians(cone_deg), rng)
    magnitude = rng.uniform(*force_N)
    return ForcePulse(
        name=name, body=surface.body, p_BoBq_B=[float(x) for x in p_B],
        force_W=[float(x) for x in magnitude * (surface.X_WB0.rotation() @ direction_B)],
        start_s=float(rng.uniform(*start_s)), duration_s=float(rng.uniform(*duration_s)),
    )
