"""Self-contained Meshcat replays of a finished run: `recording.html`.

`write_recording_html(log, scenario, path)` rebuilds only the *geometry* of the
simulated arm (a MultibodyPlant + SceneGraph with a MeshcatVisualizer, no controller,
no simulation), poses it from `log.q` at a fixed frame rate, and writes
`Meshcat.StaticHtml()`: one HTML file with Drake's meshcat viewer inlined, which
opens from disk with no server and no network.

The scene (all under ``/nsimp`` in the Meshcat tree):

- ``/nsimp/arm/...``           the arm, animated from the log (MeshcatVisualizer prefix);
- ``/nsimp/desired_path``      the desired end-effector path, a blue line (``SetLine``)
                               plus a thin translucent blue tube around it (``…/tube``),
                               since WebGL draws lines one pixel wide;
- ``/nsimp/actual_path/<k>``   the actual path of E, in chunks of two frames, each shown
                               (animated ``visible``) once the arm has passed its end: an
                               orange line plus a slightly thicker opaque orange tube, so
                               the traced part of the desired tube turns orange;
- ``/nsimp/elbow_trace/<k>``   the same for the elbow (origin of the arm's elbow body), as
                               a purple line only;
- ``/nsimp/target``            a triad (x red, y green, z blue) at the desired pose of E;
                               for a position-only task (m = 3) a blue sphere at the desired
                               position, with ``/nsimp/hand`` (a triad on E, its orientation)
                               and ``/nsimp/hand_start`` (a faint one on E, its orientation at
                               the start): the hand's orientation drift;
- ``/nsimp/forces/<name>``     one arrow per disturbance, visible while it acts: a
                               ForcePulse arrow ends at its application point and points
                               along ``force_W`` (length ∝ |F|); a NullSpaceTorque or
                               JointTorque arrow ends at the elbow and points along the
                               elbow acceleration it causes, ``J_elbow B⁻¹ τ_applied``
                               (each tip stops ARROW_STANDOFF_M short of its point on
                               the line of action, so it shows outside the link);
- ``/nsimp/ghost/...``         a semi-transparent (opacity 0.3) light-blue ghost of the
                               arm at the preferred posture q_d (a second
                               MeshcatVisualizer on its own plant; see `GhostArm`).

The camera (`default_camera`) frames the arm and the path from the front, on the side
the first force arrow comes from.

How frames are written. The arm goes through Drake's own recording: with
``Meshcat.StartRecording(fps, set_visualizations_while_recording=False)`` every
``ForcedPublish`` of the MeshcatVisualizer at context time t_k lands in frame k of
``meshcat.get_mutable_recording()`` (so the visualizer keeps owning its path names and
which frames it sends). Our own items are written straight into the same
``MeshcatAnimation`` by integer frame index, which is exact (no time → frame rounding)
and cheaper than going through ``Meshcat.SetTransform(..., time_in_recording)``.
Context times are set a quarter frame past k/fps so that Drake's ``floor(t·fps)`` maps
them to frame k despite rounding.

Reusable pieces for live scenes (e.g. `inspect`) are in `viz.meshcat_items`: `add_target_triad`, `GhostArm`,
`add_arrow` / `arrow_pose`, and `add_scene_items`.
"""

from __future__ import annotations

import gc
import threading
from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatAnimation

from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.experiments.scenario import Scenario
from nsimp_drake.viz.meshcat_host import replay_meshcat
from nsimp_drake.viz.meshcat_items import (
    ACTUAL_PATH,
    ARM_PREFIX,
    DESIRED_PATH,
    ELBOW_TRACE,
    FORCES,
    GHOST_PREFIX,
    ROOT,
    TARGET_TRIAD,
    arrow_pose,
    default_camera,
    make_visual_diagram,
)
from nsimp_drake.viz.replay_scene import add_scene_items, animate_scene_items

__all__ = [
    "ACTUAL_PATH",
    "ARM_PREFIX",
    "DESIRED_PATH",
    "ELBOW_TRACE",
    "FORCES",
    "GHOST_PREFIX",
    "TARGET_TRIAD",
    "arrow_pose",
    "write_recording_html",
]


def write_recording_html(log: RunLog, scenario: Scenario, path: Path, *, frame_rate_hz: float = 30.0,
                         meshcat: Meshcat | None = None) -> Path:
    """Writes a self-contained HTML replay of `log` (no re-simulation) to `path`; returns it.

    `scenario` is the one that produced the log: it gives the model (tool point, payload),
    the disturbances and the desired orientation. With `meshcat` given, the scene is drawn
    into it: everything under ``/nsimp`` and its recording are replaced. Otherwise the
    process's replay Meshcat is used (`viz.meshcat_host.replay_meshcat`: one server on
    localhost, reused and cleared; nothing waits for a browser).
    """
    path = _write_recording_html(log, scenario, Path(path), frame_rate_hz,
                                 replay_meshcat() if meshcat is None else meshcat)
    if threading.current_thread() is not threading.main_thread():
        # The replay's systems and scene hold the Meshcat in reference cycles. Collected later
        # on another thread, after this one has ended, they would destroy it there, which
        # Drake aborts on (a Dask worker writes replays on a thread of its own).
        gc.collect()
    return path


def _write_recording_html(log: RunLog, scenario: Scenario, path: Path, frame_rate_hz: float,
                          meshcat: Meshcat) -> Path:
    meshcat.Delete(ROOT)
    scene = add_scene_items(meshcat, log, scenario, frame_rate_hz=frame_rate_hz)

    diagram, plant = make_visual_diagram(scenario, meshcat, ARM_PREFIX)
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)

    meshcat.DeleteRecording()
    meshcat.StartRecording(frames_per_second=frame_rate_hz, set_visualizations_while_recording=False)
    animation = meshcat.get_mutable_recording()
    for k, i in enumerate(scene.frame_samples):
        # A quarter frame past k/fps: Drake maps time to frame with floor(t·fps).
        context.SetTime((k + 0.25) / frame_rate_hz)
        plant.SetPositions(plant_context, log.q[i])
        diagram.ForcedPublish(context)
    animate_scene_items(animation, scene, log, scenario)
    meshcat.StopRecording()
    animation.set_autoplay(True)
    animation.set_loop_mode(MeshcatAnimation.LoopMode.kLoopRepeat)
    animation.set_repetitions(1_000_000)
    animation.set_clamp_when_finished(True)
    meshcat.PublishRecording()

    # The live (non-animated) scene shows the first frame, so the file looks right even
    # before (or without) the animation playing.
    context.SetTime(0.0)
    plant.SetPositions(plant_context, log.q[scene.frame_samples[0]])
    diagram.ForcedPublish(context)

    camera, target = default_camera(log, scene.arrow_directions[0] if scene.arrow_directions else None)
    meshcat.SetCameraPose(camera, target)

    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(meshcat.StaticHtml(), encoding="utf-8")
    return path
