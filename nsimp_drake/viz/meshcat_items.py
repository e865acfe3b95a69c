"""Pieces of the project's Meshcat scenes, shared by the replays and the live `inspect`:
the scene's paths and colours, arrows, triads, the ghost arm, the default camera, and the
geometry-only diagram of the simulated arm."""

from __future__ import annotations

import logging
from contextlib import contextmanager

import numpy as np
from pydrake.geometry import (
    Cylinder,
    IllustrationProperties,
    Meshcat,
    MeshcatCone,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Rgba,
    Role,
    RoleAssign,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.systems.framework import Diagram, DiagramBuilder

from nsimp_drake.experiments.diagram import add_simulated_arm
from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.experiments.scenario import Scenario

ROOT = "/nsimp"
ARM_PREFIX = f"{ROOT}/arm"
GHOST_PREFIX = f"{ROOT}/ghost"
DESIRED_PATH = f"{ROOT}/desired_path"
ACTUAL_PATH = f"{ROOT}/actual_path"
ELBOW_TRACE = f"{ROOT}/elbow_trace"
TARGET_TRIAD = f"{ROOT}/target"  # a sphere instead for a position-only task
HAND_TRIAD = f"{ROOT}/hand"  # position-only task: E's orientation now
HAND_START_TRIAD = f"{ROOT}/hand_start"  # position-only task: E's orientation at the start
FORCES = f"{ROOT}/forces"

DESIRED_PATH_RGBA = Rgba(0.1, 0.35, 0.95, 1.0)
DESIRED_PATH_TUBE_RGBA = Rgba(0.1, 0.35, 0.95, 0.5)
DESIRED_PATH_TUBE_RADIUS_M = 0.003
ACTUAL_PATH_RGBA = Rgba(0.95, 0.45, 0.0, 1.0)
ACTUAL_PATH_TUBE_RADIUS_M = 0.004  # thicker than the desired tube: the traced part covers it
ELBOW_TRACE_RGBA = Rgba(0.6, 0.1, 0.75, 1.0)
FORCE_PULSE_RGBA = Rgba(0.9, 0.05, 0.05, 1.0)
GENERALIZED_FORCE_RGBA = Rgba(0.75, 0.1, 0.85, 1.0)
GHOST_RGB = (0.3, 0.6, 1.0)  # colour of the ghost; its opacity is `ghost_opacity`
GHOST_SCALE = 1.01  # the ghost is drawn 1 % larger, about the base (see GhostArm)
TARGET_RGBA = Rgba(0.1, 0.2, 0.95, 0.8)  # the position-only target sphere
TARGET_SPHERE_RADIUS_M = 0.015

# Arrow length per newton of a ForcePulse [m/N], and the range it is clipped to [m].
FORCE_ARROW_M_PER_N = 0.004
FORCE_ARROW_LENGTH_RANGE_M = (0.06, 0.5)
# Length of the arrow of a generalized disturbance (no single force to scale by) [m].
GENERALIZED_ARROW_LENGTH_M = 0.2
# An arrow's tip stops this far short of its point, along the line of action, so that it
# shows outside the link: the point may lie inside the link's visual geometry (the elbow
# does, and so does the arms' default push point, on the forearm's axis; the links of the
# project's arms are 0.06–0.075 m in radius) [m].
ARROW_STANDOFF_M = 0.085



def arrow_pose(p_W_tip: np.ndarray, direction_W: np.ndarray) -> RigidTransform:
    """X_WA of an arrow frame A: origin at the tip, +z along `direction_W` (need not be unit).

    The arrow made by `add_arrow` lies on A's negative z axis, so it points along
    `direction_W` and ends (pushes) at `p_W_tip`.
    """
    d = np.asarray(direction_W, float)
    norm = np.linalg.norm(d)
    if not norm > 0.0:
        raise ValueError(f"arrow direction must be nonzero, got {direction_W}")
    return RigidTransform(_rotation_z_to(d / norm), np.asarray(p_W_tip, float))


def add_arrow(meshcat: Meshcat, path: str, length: float, rgba: Rgba, *, radius: float = 0.008,
              head_length: float | None = None) -> None:
    """Adds an arrow at `path` in frame A of `arrow_pose`: tip at A's origin, tail at z = −length.

    A cylinder shaft plus a MeshcatCone head. Move it with `SetTransform(path, arrow_pose(...))`.
    """
    head = min(head_length if head_length is not None else 6.0 * radius, 0.5 * length)
    shaft = length - head
    # The cone's apex is at its origin and it opens towards +z: flip it to open towards −z.
    meshcat.SetObject(f"{path}/head", MeshcatCone(head, 2.5 * radius, 2.5 * radius), rgba)
    meshcat.SetTransform(f"{path}/head", RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0, 0, 0]))
    meshcat.SetObject(f"{path}/shaft", Cylinder(radius, shaft), rgba)
    meshcat.SetTransform(f"{path}/shaft", RigidTransform([0.0, 0.0, -head - 0.5 * shaft]))


def add_target_triad(meshcat: Meshcat, path: str = TARGET_TRIAD, *, length: float = 0.12,
                     radius: float = 0.005, opacity: float = 1.0) -> None:
    """Adds a triad (x red, y green, z blue cylinders) at `path`; pose it with SetTransform."""
    axes = {
        "x": (RotationMatrix.MakeYRotation(np.pi / 2), [length / 2, 0, 0], Rgba(0.9, 0.1, 0.1, opacity)),
        "y": (RotationMatrix.MakeXRotation(-np.pi / 2), [0, length / 2, 0], Rgba(0.1, 0.8, 0.1, opacity)),
        "z": (RotationMatrix(), [0, 0, length / 2], Rgba(0.1, 0.2, 0.95, opacity)),
    }
    for name, (R, p, rgba) in axes.items():
        meshcat.SetObject(f"{path}/{name}", Cylinder(radius, length), rgba)
        meshcat.SetTransform(f"{path}/{name}", RigidTransform(R, p))


class GhostArm:
    """A second, semi-transparent copy of the arm in Meshcat, posed with `set_positions(q)`.

    It has its own plant, scene graph and MeshcatVisualizer (prefix `prefix`), so it never
    touches the real arm's paths. Its colour and opacity are baked into its geometry
    (illustration ``phong/diffuse`` = (rgb, opacity)) rather than set as a Meshcat property
    of the prefix: Meshcat replays a saved scene tree (StaticHtml, or a browser that
    connects late) parent first, so a property on the prefix would reach the browser
    before the geometry below it exists and be lost. With `rgb` None the model's own
    colours are kept, at the given opacity.
    """

    def __init__(self, meshcat: Meshcat, scenario: Scenario, *, prefix: str = GHOST_PREFIX,
                 opacity: float = 0.3, rgb: tuple[float, float, float] | None = GHOST_RGB):
        if not 0.0 <= opacity <= 1.0:
            raise ValueError(f"ghost opacity must be in [0, 1], got {opacity}")
        self.prefix = prefix
        self.opacity = float(opacity)
        self._diagram, self._plant = make_visual_diagram(scenario, meshcat, prefix,
                                                          recolour=(rgb, self.opacity))
        self._context = self._diagram.CreateDefaultContext()
        self._plant_context = self._plant.GetMyMutableContextFromRoot(self._context)
        # Scaled up about the base by GHOST_SCALE, so that where it coincides with the
        # arm its surfaces lie just outside instead of z-fighting with them.
        meshcat.SetTransform(prefix, np.diag([GHOST_SCALE, GHOST_SCALE, GHOST_SCALE, 1.0]))

    @property
    def plant(self) -> MultibodyPlant:
        """The ghost's own plant (the simulated arm's model)."""
        return self._plant

    def set_positions(self, q: np.ndarray) -> None:
        """Poses the ghost at q [rad] (publishes to Meshcat now)."""
        self._plant.SetPositions(self._plant_context, np.asarray(q, float))
        self._diagram.ForcedPublish(self._context)


def default_camera(log: RunLog, arrow_direction_W: np.ndarray | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """(camera position, target) in W [m] that frame the arm and the hand's path.

    The arm's base stands at the origin and it reaches along +x; the view looks from the front
    right (+x, −y), a little from above, so that both the arm's plane and sideways (y)
    motions of the elbow show, at a point between the arm's middle and the path's centre, from a distance
    that grows with the size of the path (Meshcat's default camera has a 75° field of view).
    With `arrow_direction_W` (a force arrow's direction), the camera moves to the side the
    arrow comes from (−y for a +y push), so the arrow is in front of the arm, not behind it.
    """
    lower, upper = log.p_WE_desired.min(axis=0), log.p_WE_desired.max(axis=0)
    path_centre = 0.5 * (lower + upper)
    target = np.array([0.5 * path_centre[0], 0.5 * path_centre[1], 0.5 * (0.5 + path_centre[2])])
    extent = float(np.linalg.norm(upper - lower))
    distance = float(np.clip(0.85 + 0.5 * extent, 0.85, 3.0))
    side = -1.0
    if arrow_direction_W is not None and abs(arrow_direction_W[1]) > 0.1 * np.linalg.norm(arrow_direction_W):
        side = -float(np.sign(arrow_direction_W[1]))
    direction = np.array([0.7, side * 1.0, 0.5])
    camera = target + distance * direction / np.linalg.norm(direction)
    return camera, target


def make_visual_diagram(scenario: Scenario, meshcat: Meshcat, prefix: str, *,
                         recolour: tuple[tuple[float, float, float] | None, float] | None = None,
                         ) -> tuple[Diagram, MultibodyPlant]:
    """Plant + SceneGraph of the simulated arm with a MeshcatVisualizer at `prefix`.

    With `recolour` = (rgb or None, alpha), every illustration geometry gets that diffuse
    colour (its own colour if rgb is None) and alpha.
    """
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.0), builder)
    add_simulated_arm(plant, scenario)
    plant.Finalize()
    if recolour is not None:
        rgb, alpha = recolour
        inspector = scene_graph.model_inspector()
        for geometry_id in inspector.GetAllGeometryIds():
            old = inspector.GetIllustrationProperties(geometry_id)
            if old is None:
                continue
            properties = IllustrationProperties(old)
            if rgb is None:
                base = old.GetPropertyOrDefault("phong", "diffuse", Rgba(0.9, 0.9, 0.9, 1.0))
                rgb_here = (base.r(), base.g(), base.b())
            else:
                rgb_here = rgb
            properties.UpdateProperty("phong", "diffuse", Rgba(*rgb_here, alpha))
            with _quiet_drake_warnings():  # the "before visualizer initialization" notice
                scene_graph.AssignRole(plant.get_source_id(), geometry_id, properties,
                                       RoleAssign.kReplace)
    params = MeshcatVisualizerParams(role=Role.kIllustration, prefix=prefix,
                                     delete_on_initialization_event=False)
    MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
    diagram = builder.Build()
    diagram.set_name(f"replay{prefix.replace('/', '_')}")
    return diagram, plant


@contextmanager
def _quiet_drake_warnings():
    logger = logging.getLogger("drake")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)


def _rotation_z_to(d: np.ndarray) -> RotationMatrix:
    """A rotation whose z axis is the unit vector d."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, d)
    x /= np.linalg.norm(x)
    y = np.cross(d, x)
    return RotationMatrix(np.column_stack((x, y, d)))
