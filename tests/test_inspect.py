"""Headless tests of `inspect` (nsimp_drake.viz.inspect_session): no browser, a Meshcat server only.

One scripted session of diagrams/interactive.yaml runs as fast as possible
(realtime_rate 0) and is driven from `on_step` through Meshcat's own API: sliders with
`Meshcat.SetSliderValue`, buttons with `InspectSession.press`, which hands Meshcat the
websocket message a browser sends on a click (so the click is counted by
`Meshcat.GetButtonClicks`, as a real one). Nothing waits for a connection.

The schedule (simulated time):

- 0.3 s: K_q = 20, push duration 1.5 s, "Push elbow" (40 N, the default force);
- 3.3 s: K_q = 160, the same push;
- 6.3 s: target x +0.05 m, z −0.03 m, yaw +0.1 rad;
- 8.1 s: a push, and at 8.3 s "Reset" while it acts and the target is moved;
- 8.6 s: the run ends by its duration.

Measured with this schedule (Drake 1.51): elbow deflection 15.6 mm and joint motion
0.100 rad at K_q 20, 2.1 mm and 0.013 rad at K_q 160 (ratio 7.5); hand deviation peak
0.191 mm (at 1 kHz) under either push, 0.004 mm or less from 0.3 s after it ends; hand at
the moved target within 0.075 mm and 1.3e-4 rad 1.8 s after the sliders moved, deviating
at most 0.001 mm on the way; desired position steps at most 2.1 mm per 20 ms chunk; after
the reset q = q0 and ν = 0 to 1e-18.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from nsimp_drake.control.orientation import orientation_error
from nsimp_drake.experiments.diagram import make_plant_dynamics
from nsimp_drake.experiments.scenario import load_scenario
from nsimp_drake.tasks.interactive_target_source import InteractiveTargetSource
from nsimp_drake.viz.inspect import run_inspect
from nsimp_drake.viz.inspect_gui import (
    BUTTON_PUSH,
    BUTTON_RESET,
    BUTTON_STOP,
    CHUNK_S,
    SLIDER_K_Q,
    SLIDER_PUSH_DURATION,
    TARGET_SLIDERS,
    InspectResult,
)
from nsimp_drake.viz.inspect_session import InspectSession
from nsimp_drake.viz.meshcat_host import make_meshcat

REPO = Path(__file__).resolve().parents[1]
SCENARIO = REPO / "diagrams" / "interactive.yaml"

PUSH_1_S, PUSH_2_S, TARGET_S, PUSH_3_S, RESET_S, END_S = 0.3, 3.3, 6.3, 8.1, 8.3, 8.6
PUSH_DURATION_S = 1.5
TARGET_OFFSET = np.array([0.05, 0.0, -0.03, 0.0, 0.0, 0.1])  # x, y, z [m], roll, pitch, yaw [rad]

# Bounds, about 2-3x the measured values (see the module docstring).
HAND_PEAK_BOUND_M = 0.5e-3
HAND_SETTLED_BOUND_M = 1e-5
TARGET_REACHED_BOUND_M = 0.2e-3
TARGET_TRACKING_BOUND_M = 3e-6


@pytest.fixture(scope="module")
def meshcat() -> Meshcat:
    return make_meshcat()


class _Script:
    """The on_step callback of the scripted session; remembers what it did and saw."""

    def __init__(self):
        self.done: set[str] = set()
        self.clicks_after_reset: int | None = None
        self.sliders_after_reset: list[float] | None = None

    def once(self, session: InspectSession, name: str, at_s: float) -> bool:
        if name in self.done or session.time < at_s - 1e-9:
            return False
        self.done.add(name)
        return True

    def __call__(self, session: InspectSession) -> None:
        meshcat = session.meshcat
        if self.once(session, "push 1", PUSH_1_S):
            meshcat.SetSliderValue(SLIDER_K_Q, 20.0)
            meshcat.SetSliderValue(SLIDER_PUSH_DURATION, PUSH_DURATION_S)
            session.press(BUTTON_PUSH)
        if self.once(session, "push 2", PUSH_2_S):
            meshcat.SetSliderValue(SLIDER_K_Q, 160.0)
            session.press(BUTTON_PUSH)
        if self.once(session, "target", TARGET_S):
            for name, value in zip(TARGET_SLIDERS, TARGET_OFFSET):
                meshcat.SetSliderValue(name, value)
        if self.once(session, "push 3", PUSH_3_S):
            session.press(BUTTON_PUSH)
        if self.once(session, "reset", RESET_S):
            session.press(BUTTON_RESET)
        if "reset" in self.done and self.sliders_after_reset is None and session.resets:
            self.sliders_after_reset = [meshcat.GetSliderValue(name) for name in TARGET_SLIDERS]
            self.clicks_after_reset = meshcat.GetButtonClicks(BUTTON_PUSH)


@pytest.fixture(scope="module")
def scripted(meshcat) -> tuple[InspectResult, _Script]:
    script = _Script()
    result = run_inspect(SCENARIO, duration_s=END_S, meshcat=meshcat, realtime_rate=0.0,
                         on_step=script, print_period_s=None)
    return result, script


def _window(result: InspectResult, start_s: float, end_s: float) -> np.ndarray:
    return (result.t > start_s + 1e-9) & (result.t <= end_s + 1e-9)


def _press_index(result: InspectResult, t_s: float) -> int:
    """The sample at which the press at t_s is read (the push starts from this state)."""
    return int(np.flatnonzero(result.t >= t_s - 1e-9)[0])


def _deflection(result: InspectResult, start_s: float, end_s: float) -> tuple[float, float]:
    """(largest elbow displacement [m], largest joint motion [rad]) from the state at start_s."""
    i0 = _press_index(result, start_s)
    window = _window(result, start_s, end_s)
    elbow = np.linalg.norm(result.elbow_W[window] - result.elbow_W[i0], axis=1).max()
    joints = np.abs(result.q[window] - result.q[i0]).max()
    return float(elbow), float(joints)


# ------------------------------------------------------------------------------ the session
def test_the_url_is_printed_and_returned(meshcat, capsys):
    result = run_inspect(SCENARIO, duration_s=0.04, meshcat=meshcat, realtime_rate=0.0)
    assert result.meshcat_url == meshcat.web_url() and result.meshcat_url.startswith("http://")
    printed = capsys.readouterr().out
    assert f"Meshcat: {meshcat.web_url()}" in printed
    assert "hand deviation" in printed  # the terminal readout


def test_presses_go_through_meshcat_as_clicks(scripted, meshcat):
    result, script = scripted
    assert [round(p.start_s, 6) for p in result.pushes] == [PUSH_1_S, PUSH_2_S, PUSH_3_S]
    assert script.clicks_after_reset == 3  # counted by Meshcat.GetButtonClicks
    assert meshcat.GetButtonClicks(BUTTON_RESET) == 1


def test_push_is_sideways_to_the_arm_plane_with_the_slider_force(scripted):
    """At q0 the arm lies in the x-z plane: the shoulder-elbow-wrist normal is +y."""
    result, _ = scripted
    push = result.pushes[0]
    np.testing.assert_allclose(push.force_W, [0.0, 40.0, 0.0], atol=1e-9)
    assert push.duration_s == pytest.approx(PUSH_DURATION_S)
    acting = result.t[result.pushing]
    first = acting[acting < PUSH_2_S]
    assert first.min() == pytest.approx(PUSH_1_S + CHUNK_S, abs=1e-9)
    assert first.max() == pytest.approx(PUSH_1_S + PUSH_DURATION_S - CHUNK_S, abs=1e-9)


def test_push_moves_the_elbow_not_the_hand(scripted):
    result, _ = scripted
    elbow, joints = _deflection(result, PUSH_1_S, PUSH_2_S)
    assert elbow > 0.01 and joints > 0.05, (elbow, joints)
    window = _window(result, PUSH_1_S, PUSH_2_S)
    peak = result.hand_deviation_peak_m[window].max()
    assert peak < HAND_PEAK_BOUND_M, f"hand moved {peak * 1e3:.3f} mm under the push"
    after = _window(result, PUSH_1_S + PUSH_DURATION_S + 0.3, PUSH_2_S)
    assert result.hand_deviation_m[after].max() < HAND_SETTLED_BOUND_M


def test_stiffer_null_space_deflects_less(scripted):
    result, _ = scripted
    i1, i2 = _press_index(result, PUSH_1_S) + 1, _press_index(result, PUSH_2_S) + 1
    assert np.all(result.K_q[i1] == 20.0) and np.all(result.K_q[i2] == 160.0)
    soft, _ = _deflection(result, PUSH_1_S, PUSH_2_S)
    stiff, _ = _deflection(result, PUSH_2_S, TARGET_S)
    assert soft / stiff > 2.0, (soft, stiff)
    peak = result.hand_deviation_peak_m[_window(result, PUSH_2_S, TARGET_S)].max()
    assert peak < HAND_PEAK_BOUND_M


def test_target_sliders_move_the_hand_there_smoothly(scripted):
    result, _ = scripted
    scenario = load_scenario(SCENARIO)
    dynamics = make_plant_dynamics(scenario)
    X_start = dynamics.pose(np.asarray(scenario.q0, float))
    i = _press_index(result, PUSH_3_S)  # 1.8 s after the sliders moved
    p_goal = X_start.translation() + TARGET_OFFSET[:3]
    assert np.linalg.norm(result.p_WE[i] - p_goal) < TARGET_REACHED_BOUND_M
    R_goal = RotationMatrix(RollPitchYaw(TARGET_OFFSET[3:])) @ X_start.rotation()
    assert np.linalg.norm(orientation_error(R_goal, dynamics.pose(result.q[i]).rotation())) < 4e-4
    np.testing.assert_allclose(result.target_offset[i], TARGET_OFFSET, atol=1e-12)
    # The desired position moves in steps of ~0.11 m/s x 20 ms, not in one 58 mm jump.
    moving = _window(result, TARGET_S - CHUNK_S, PUSH_3_S)
    steps = np.linalg.norm(np.diff(result.p_WE_desired[moving], axis=0), axis=1)
    assert steps.max() < 0.004, steps.max()
    assert result.hand_deviation_peak_m[_window(result, TARGET_S, PUSH_3_S)].max() < TARGET_TRACKING_BOUND_M


def test_reset_restores_q0_at_rest(scripted):
    result, script = scripted
    assert result.resets == [pytest.approx(RESET_S)]
    after = _window(result, RESET_S, END_S)
    assert after.sum() >= 10
    np.testing.assert_allclose(result.q[after], np.tile(result.q0, (after.sum(), 1)), atol=1e-6)
    assert np.abs(result.v[after]).max() < 1e-5
    assert not result.pushing[after].any()  # the push of 8.1 s was cancelled
    assert np.all(result.target_offset[after] == 0.0)
    assert script.sliders_after_reset == [0.0] * 6
    # The estimator restarted from rest at q0: no transient at the hand after the reset.
    assert result.hand_deviation_peak_m[after].max() < 1e-6
    assert np.abs(result.nu[after]).max() < 1e-5


def test_duration_stops_on_its_own(scripted):
    result, _ = scripted
    assert result.stop_reason == "duration"
    assert result.t[-1] == pytest.approx(END_S, abs=1e-9)
    np.testing.assert_allclose(np.diff(result.t), CHUNK_S, atol=1e-9)


def test_stop_button_ends_a_run_without_duration(meshcat):
    def on_step(session: InspectSession) -> None:
        if session.time >= 0.1 - 1e-9:
            session.press(BUTTON_STOP)

    result = run_inspect(SCENARIO, meshcat=meshcat, realtime_rate=0.0, on_step=on_step,
                         print_period_s=None)
    assert result.stop_reason == "stop button"
    assert result.t[-1] == pytest.approx(0.1, abs=1e-9)


def test_script_help_and_duration(tmp_path):
    script = REPO / "scripts" / "inspect_arm.py"
    help_text = subprocess.run([sys.executable, str(script), "--help"], capture_output=True,
                               text=True, timeout=60, check=True).stdout
    assert "Push elbow" in help_text and "--duration" in help_text
    run = subprocess.run([sys.executable, str(script), str(SCENARIO), "--duration", "0.3",
                          "--graphviz", str(tmp_path / "diagram.dot")],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert "Meshcat: http://" in run.stdout
    assert "stopped (duration) at t = 0.30 s" in run.stdout
    assert "elbow_push" in (tmp_path / "diagram.dot").read_text()


# ------------------------------------------------------------------ the target source alone
def test_target_source_velocity_and_acceleration_match_its_pose():
    """V and A are the filter's own: p_(k+1) − p_k = h v_(k+1), v_(k+1) − v_k = h a_k, and
    R_(k+1) R_kᵀ = exp(h ω_(k+1)); a 0.1 m step peaks at ≈ 0.1·ω/e m/s and settles."""
    h = 1e-3
    X_start = RigidTransform(RollPitchYaw(0.2, -0.1, 0.3), [0.6, 0.0, 0.3])
    builder = DiagramBuilder()
    source = builder.AddSystem(InteractiveTargetSource(X_start, period_s=h, bandwidth_rad_s=5.0))
    logs = {name: LogVectorOutput(source.GetOutputPort(name), builder, h)
            for name in ("p_WE_desired", "V_WE_desired", "A_WE_desired")}
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    source_context = source.GetMyMutableContextFromRoot(context)
    source.set_offset(source_context, [0.1, 0.0, 0.0], [0.0, 0.0, 0.3])
    poses = []
    for k in range(1, 3001):
        simulator.AdvanceTo(k * h)
        if k <= 200:
            poses.append(source.current_sample(source_context))
    p, V, A = (logs[name].FindLog(context).data().T for name in ("p_WE_desired", "V_WE_desired",
                                                               "A_WE_desired"))
    t = logs["p_WE_desired"].FindLog(context).sample_times()
    np.testing.assert_allclose(np.diff(p, axis=0), h * V[1:, 3:], atol=1e-12)
    np.testing.assert_allclose(np.diff(V, axis=0), h * A[:-1], atol=1e-12)
    for a, b in zip(poses[:-1], poses[1:]):
        w = (b.R_WE @ a.R_WE.inverse()).ToAngleAxis()
        np.testing.assert_allclose(w.angle() * w.axis(), h * b.V_WE[:3], atol=1e-9)
    speed = np.linalg.norm(V[:, 3:], axis=1).max()
    assert 0.1 * 5.0 / np.e * 0.97 < speed < 0.1 * 5.0 / np.e * 1.03
    final = source.current_sample(source_context)
    goal = source.commanded_pose(source_context)
    np.testing.assert_allclose(final.p_WE, goal.translation(), atol=1e-6)
    # The live trajectory replays what was output.
    trajectory = source.trajectory()
    for k in (0, 10, 150, 1999):
        np.testing.assert_allclose(trajectory.sample(t[k]).p_WE, p[k], atol=1e-15)
        np.testing.assert_allclose(trajectory.sample(t[k]).V_WE, V[k], atol=1e-15)
