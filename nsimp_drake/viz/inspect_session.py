"""The live loop of `nsimp-drake inspect` (see `viz.inspect` for what it shows and does)."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from nsimp_drake.control.nullspace import NullSpaceBasis, nullspace_inverse
from nsimp_drake.control.singularity import nullspace_basis_at
from nsimp_drake.controllers.configs import NullSpaceImpedanceConfig
from nsimp_drake.experiments.diagram import DiagramHandles, check_scenario, make_diagram
from nsimp_drake.experiments.interrupts import pending_signal
from nsimp_drake.experiments.scenario import Scenario
from nsimp_drake.experiments.simulation import run_status
from nsimp_drake.plant.elbow_push import ElbowPush, swivel_direction
from nsimp_drake.plant.measurement_noise import seed_noise
from nsimp_drake.tasks.interactive_target_source import InteractiveTargetSource
from nsimp_drake.validation import FieldError, Verbatim, check_number
from nsimp_drake.viz.inspect_gui import (
    BUTTON_PUSH,
    BUTTON_RESET,
    BUTTON_STOP,
    CHUNK_S,
    D_Q_RANGE,
    DEFAULT_PUSH_DURATION_S,
    DEFAULT_PUSH_FORCE_N,
    DEVIATION_READOUT_RANGE,
    GOAL_TRIAD,
    K_Q_RANGE,
    NU_READOUT_RANGE,
    PUSH_ARROW,
    PUSH_DURATION_RANGE,
    PUSH_FORCE_RANGE,
    READOUT_DEVIATION,
    READOUT_NU,
    READOUT_PERIOD_S,
    SLIDER_D_Q,
    SLIDER_K_Q,
    SLIDER_PUSH_DURATION,
    SLIDER_PUSH_FORCE,
    TARGET_POSITION_RANGE,
    TARGET_ROTATION_RANGE,
    TARGET_SLIDERS,
    InspectResult,
    InspectSample,
    PushEvent,
    gui_message,
)
from nsimp_drake.viz.meshcat_items import (
    ARROW_STANDOFF_M,
    FORCE_ARROW_LENGTH_RANGE_M,
    FORCE_ARROW_M_PER_N,
    FORCE_PULSE_RGBA,
    TARGET_TRIAD,
    GhostArm,
    add_arrow,
    add_target_triad,
    arrow_pose,
    default_camera,
)

__all__ = ["InspectSession"]


class InspectSession:
    """The live loop of `run_inspect`: diagram, simulator, GUI and scene.

    `on_step(session)` receives this object between chunks. Useful members: `meshcat`,
    `time` (simulated [s]), `latest` (the last InspectSample), `samples`, `pushes`,
    `press(button)`, `set_slider(name, value)`, `stop()`, and `handles`, `simulator`.
    """

    @staticmethod
    def check(scenario: Scenario, realtime_rate: float) -> None:
        """FieldError unless `scenario` and `realtime_rate` can make a session (before any
        Meshcat starts): the null-space controller, a rate >= 0, and `check_scenario`."""
        if not isinstance(scenario.controller, NullSpaceImpedanceConfig):
            raise FieldError("controller", "!NullSpaceImpedanceConfig {...}, whose K_q and D_q the "
                             "sliders set", Verbatim(f"!{type(scenario.controller).__name__}"))
        check_number("--realtime-rate", realtime_rate, 0.0, unit="0: as fast as possible")
        check_scenario(scenario, check_trajectory=False)  # the live target replaces it

    def __init__(self, scenario: Scenario, meshcat: Meshcat, realtime_rate: float,
                 print_period_s: float | None, graphviz_path: str | Path | None = None):
        self.check(scenario, realtime_rate)
        self.scenario = scenario
        self.meshcat = meshcat
        self.print_period_s = print_period_s
        period = scenario.controller.period_s
        self._push_system: ElbowPush | None = None
        self._target_source: InteractiveTargetSource | None = None

        def make_target(X_WE0: RigidTransform) -> InteractiveTargetSource:
            self._target_source = InteractiveTargetSource(X_WE0, period_s=period)
            return self._target_source

        arm = scenario.load_arm()
        self._swivel_bodies = arm.swivel_bodies()

        def add_push(builder, plant):
            self._push_system = builder.AddNamedSystem(
                "elbow_push", ElbowPush(plant, arm.elbow_body, arm.data.elbow_push_point))
            return [self._push_system.GetOutputPort("applied_spatial_force")]

        self.diagram, self.handles = make_diagram(scenario, meshcat, extra_spatial_forces=add_push,
                                                  trajectory_source=make_target)
        handles: DiagramHandles = self.handles
        if graphviz_path is not None:
            Path(graphviz_path).write_text(self.diagram.GetGraphvizString(max_depth=1))
        self.push_system: ElbowPush = self._push_system
        self.target_source: InteractiveTargetSource = self._target_source
        self.controller = handles.controller
        self.simulator = Simulator(self.diagram)
        ApplySimulatorConfig(scenario.simulator, self.simulator)
        self.simulator.set_target_realtime_rate(realtime_rate)
        self.context = self.simulator.get_mutable_context()
        self.plant = handles.plant
        self.plant_context = self.plant.GetMyMutableContextFromRoot(self.context)
        self.controller_context = self.controller.GetMyMutableContextFromRoot(self.context)
        self.source_context = self.target_source.GetMyMutableContextFromRoot(self.context)
        self.push_context = self.push_system.GetMyMutableContextFromRoot(self.context)
        self.q0 = np.asarray(handles.q0, float)
        self.n = self.plant.num_positions()
        m = scenario.controller.task_dimension
        self._m = m
        self._basis = NullSpaceBasis.anchored_at(handles.plant_dynamics.jacobian(self.q0)[:m])
        self._elbow_body = self.plant.GetBodyByName(arm.elbow_body)
        gains = scenario.controller.gains.matrices(self.n, m)
        self.K_q = np.diag(gains.K_q).copy()
        self.D_q = np.diag(gains.D_q).copy()

        self.samples: list[InspectSample] = []
        self.pushes: list[PushEvent] = []
        self.resets: list[float] = []
        self.stop_reason = ""
        self._stop_requested = False
        self._button_seen: dict[str, int] = {}
        self._extra_clicks: dict[str, int] = {}
        self._slider_seen: dict[str, float] = {}
        self._arrow_shown = False
        self._last_print = -np.inf
        self._last_readout = -np.inf

        self.plant.SetPositions(self.plant_context, self.q0)
        self.plant.SetVelocities(self.plant_context, np.zeros(self.plant.num_velocities()))
        seed_noise(self.diagram, self.context, scenario.plant_effects.noise)
        self._setup_gui()
        self._setup_scene()
        self.simulator.Initialize()

    # ---------------------------------------------------------------- public API
    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self.context.get_time()

    @property
    def latest(self) -> InspectSample | None:
        """The newest sample (None before the first chunk)."""
        return self.samples[-1] if self.samples else None

    def press(self, button: str) -> None:
        """Clicks `button` as a browser would: Meshcat receives the websocket message of a
        click, and the next poll (before the next chunk) acts on it.

        Uses `Meshcat._InjectWebsocketMessage` (pydrake binds it; the name is underscored);
        without it, the click is counted here instead and handled the same way.
        """
        if button not in (BUTTON_PUSH, BUTTON_RESET, BUTTON_STOP):
            raise ValueError(f"no button {button!r}; the buttons are {BUTTON_PUSH!r}, "
                             f"{BUTTON_RESET!r}, {BUTTON_STOP!r}")
        inject = getattr(self.meshcat, "_InjectWebsocketMessage", None)
        if inject is not None:
            inject(gui_message({"type": "button", "name": button}))
        else:  # pragma: no cover - every pydrake 1.x binds it
            self._extra_clicks[button] = self._extra_clicks.get(button, 0) + 1

    def set_slider(self, name: str, value: float) -> float:
        """`Meshcat.SetSliderValue`: sets a slider as the user would; returns the value set
        (clipped to the range and rounded to the step)."""
        return self.meshcat.SetSliderValue(name, float(value))

    def stop(self) -> None:
        """Ends the run after this chunk."""
        self._stop_requested = True
        self.stop_reason = self.stop_reason or "session.stop()"

    def result(self, wall_time_s: float = 0.0) -> InspectResult:
        """The samples so far as an InspectResult."""
        return InspectResult.from_samples(
            self.samples, meshcat_url=self.meshcat.web_url(), q0=self.q0.copy(),
            pushes=list(self.pushes), resets=list(self.resets), stop_reason=self.stop_reason,
            wall_time_s=wall_time_s)

    # ---------------------------------------------------------------- GUI
    def _setup_gui(self) -> None:
        meshcat = self.meshcat
        ours = (SLIDER_K_Q, SLIDER_D_Q, *TARGET_SLIDERS, SLIDER_PUSH_FORCE, SLIDER_PUSH_DURATION,
                READOUT_DEVIATION, READOUT_NU)
        existing = set(meshcat.GetSliderNames())
        for name in ours:
            if name in existing:
                meshcat.DeleteSlider(name)
        buttons = set(meshcat.GetButtonNames())
        for name in (BUTTON_PUSH, BUTTON_RESET, BUTTON_STOP):
            if name in buttons:
                meshcat.DeleteButton(name)

        def add(name, limits, value):
            low, high, step = limits
            self._slider_seen[name] = meshcat.AddSlider(name, low, high, step, float(np.clip(value, low, high)))

        add(SLIDER_K_Q, K_Q_RANGE, float(np.mean(self.K_q)))
        add(SLIDER_D_Q, D_Q_RANGE, float(np.mean(self.D_q)))
        for i, name in enumerate(TARGET_SLIDERS):
            add(name, TARGET_POSITION_RANGE if i < 3 else TARGET_ROTATION_RANGE, 0.0)
        add(SLIDER_PUSH_FORCE, PUSH_FORCE_RANGE, DEFAULT_PUSH_FORCE_N)
        add(SLIDER_PUSH_DURATION, PUSH_DURATION_RANGE, DEFAULT_PUSH_DURATION_S)
        meshcat.AddButton(BUTTON_PUSH, "KeyP")
        meshcat.AddButton(BUTTON_RESET, "KeyR")
        meshcat.AddButton(BUTTON_STOP)
        add(READOUT_DEVIATION, DEVIATION_READOUT_RANGE, 0.0)
        add(READOUT_NU, NU_READOUT_RANGE, 0.0)
        for name in (BUTTON_PUSH, BUTTON_RESET, BUTTON_STOP):
            self._button_seen[name] = 0

    def _clicks(self, name: str) -> int:
        total = self.meshcat.GetButtonClicks(name) + self._extra_clicks.get(name, 0)
        new = total - self._button_seen[name]
        self._button_seen[name] = total
        return new

    def _poll(self) -> None:
        """Reads the GUI and applies what changed (buttons: reset, then push, then stop)."""
        meshcat = self.meshcat
        K_q = meshcat.GetSliderValue(SLIDER_K_Q)
        D_q = meshcat.GetSliderValue(SLIDER_D_Q)
        if K_q != self._slider_seen[SLIDER_K_Q] or D_q != self._slider_seen[SLIDER_D_Q]:
            self._slider_seen[SLIDER_K_Q], self._slider_seen[SLIDER_D_Q] = K_q, D_q
            self.K_q, self.D_q = np.full(self.n, K_q), np.full(self.n, D_q)
            self.controller.set_nullspace_gains(self.controller_context, self.K_q, self.D_q)
        offset = np.array([meshcat.GetSliderValue(name) for name in TARGET_SLIDERS])
        if not np.array_equal(offset, self.target_source.offset(self.source_context)):
            self.target_source.set_offset(self.source_context, offset[:3], offset[3:])
        if self._clicks(BUTTON_RESET) > 0:
            self._reset()
        if self._clicks(BUTTON_PUSH) > 0:
            self._push()
        if self._clicks(BUTTON_STOP) > 0:
            self._stop_requested = True
            self.stop_reason = self.stop_reason or "stop button"

    def _push(self) -> None:
        magnitude = self.meshcat.GetSliderValue(SLIDER_PUSH_FORCE)
        duration = self.meshcat.GetSliderValue(SLIDER_PUSH_DURATION)
        direction = swivel_direction(self.plant, self.plant_context, self._swivel_bodies)
        force = magnitude * direction
        t = self.time
        self.push_system.start(self.push_context, t, force, duration)
        self.pushes.append(PushEvent(t, duration, force))
        if magnitude > 0.0:
            length = float(np.clip(FORCE_ARROW_M_PER_N * magnitude, *FORCE_ARROW_LENGTH_RANGE_M))
            self.meshcat.Delete(PUSH_ARROW)
            add_arrow(self.meshcat, PUSH_ARROW, length, FORCE_PULSE_RGBA, radius=0.01)
            self._arrow_shown = False
            self.meshcat.SetProperty(PUSH_ARROW, "visible", False)

    def _reset(self) -> None:
        self.plant.SetPositions(self.plant_context, self.q0)
        self.plant.SetVelocities(self.plant_context, np.zeros(self.plant.num_velocities()))
        self.push_system.cancel(self.push_context)
        self.target_source.reset(self.source_context)
        for name in TARGET_SLIDERS:
            self.meshcat.SetSliderValue(name, 0.0)
        # Re-runs every initialization event: the controller's estimator restarts from (q0, 0).
        self.simulator.Initialize()
        self.resets.append(self.time)

    # ---------------------------------------------------------------- scene
    def _setup_scene(self) -> None:
        meshcat = self.meshcat
        meshcat.Delete("/nsimp")
        self.ghost = GhostArm(meshcat, self.scenario)
        self.ghost.set_positions(self.scenario.preferred_posture())
        add_target_triad(meshcat, TARGET_TRIAD)
        add_target_triad(meshcat, GOAL_TRIAD, length=0.08, radius=0.004, opacity=0.35)
        X_start = self.target_source.X_WE_start()
        meshcat.SetTransform(TARGET_TRIAD, X_start)
        meshcat.SetTransform(GOAL_TRIAD, X_start)
        camera, target = default_camera(SimpleNamespace(p_WE_desired=X_start.translation()[None, :]),
                                        np.array([0.0, 1.0, 0.0]))
        meshcat.SetCameraPose(camera, target)

    def _update_scene(self, sample: InspectSample) -> None:
        meshcat = self.meshcat
        meshcat.SetTransform(TARGET_TRIAD, self.target_source.current_sample(self.source_context).X_WE())
        meshcat.SetTransform(GOAL_TRIAD, self.target_source.commanded_pose(self.source_context))
        acting = bool(np.linalg.norm(sample.push_force_W) > 0.0)
        if acting:
            X_WB = self.plant.EvalBodyPoseInWorld(self.plant_context, self._elbow_body)
            p_WBq = X_WB @ self.push_system.p_BoBq_B
            unit = sample.push_force_W / np.linalg.norm(sample.push_force_W)
            meshcat.SetTransform(PUSH_ARROW, arrow_pose(p_WBq - ARROW_STANDOFF_M * unit, unit))
        if acting != self._arrow_shown and (acting or meshcat.HasPath(PUSH_ARROW)):
            meshcat.SetProperty(PUSH_ARROW, "visible", acting)
            self._arrow_shown = acting

    # ---------------------------------------------------------------- loop
    def _sample(self, peak: float) -> InspectSample:
        dynamics = self.handles.plant_dynamics
        q = self.plant.GetPositions(self.plant_context).copy()
        v = self.plant.GetVelocities(self.plant_context).copy()
        p_WE = dynamics.pose(q).translation().copy()
        p_d = self.target_source.current_sample(self.source_context).p_WE
        J, B = dynamics.jacobian(q)[: self._m], dynamics.mass_matrix(q)
        nu = nullspace_inverse(nullspace_basis_at(  # with the law's own damping, as the log's ν
            self._basis, J, B, self.scenario.controller.singularity), B) @ v
        deviation = float(np.linalg.norm(p_d - p_WE))
        push_force = (self.push_system.force(self.push_context)
                      if self.push_system.is_active(self.push_context) else np.zeros(3))
        return InspectSample(
            t=self.time, q=q, v=v, p_WE=p_WE, p_WE_desired=p_d.copy(), hand_deviation_m=deviation,
            hand_deviation_peak_m=max(peak, deviation),
            elbow_W=self.plant.EvalBodyPoseInWorld(self.plant_context, self._elbow_body).translation().copy(),
            nu=np.asarray(nu, float).reshape(-1), K_q=self.K_q.copy(), D_q=self.D_q.copy(),
            target_offset=self.target_source.offset(self.source_context), push_force_W=push_force)

    def _chunk_peak_and_clear_logs(self) -> float:
        """The largest hand deviation in the state log since the last chunk; then empties
        every logger, so a run of hours does not grow without bound."""
        peak = 0.0
        log = self.handles.loggers["state"].FindMutableLog(self.context)
        times, data = log.sample_times(), log.data()
        if times.size:
            dynamics = self.handles.plant_dynamics
            trajectory = self.target_source.trajectory()
            for k in range(times.size):
                p_WE = dynamics.pose(data[: self.n, k]).translation()
                peak = max(peak, float(np.linalg.norm(trajectory.sample(times[k]).p_WE - p_WE)))
        for logger in self.handles.loggers.values():
            logger.FindMutableLog(self.context).Clear()
        return peak

    def _readouts(self, sample: InspectSample, force: bool = False) -> None:
        now = time.perf_counter()
        if force or now - self._last_readout >= READOUT_PERIOD_S:
            self._last_readout = now
            self.meshcat.SetSliderValue(READOUT_DEVIATION, sample.hand_deviation_m * 1e3)
            self.meshcat.SetSliderValue(READOUT_NU, float(np.linalg.norm(sample.nu)))
        if self.print_period_s is not None and (force or now - self._last_print >= self.print_period_s):
            self._last_print = now
            push = "  PUSH" if np.any(sample.push_force_W) else ""
            print(f"t = {sample.t:8.2f} s   hand deviation {sample.hand_deviation_m * 1e3:7.3f} mm   "
                  f"|nu| {np.linalg.norm(sample.nu):6.3f} rad/s   K_q {np.mean(sample.K_q):5.1f}   "
                  f"D_q {np.mean(sample.D_q):4.1f}{push}", flush=True)

    def run(self, duration_s: float | None, on_step: Callable[["InspectSession"], None] | None
            ) -> InspectResult:
        """Runs until stopped or until simulated time reaches `duration_s`."""
        wall_start = time.perf_counter()
        try:
            while True:
                if duration_s is not None and self.time >= duration_s - 1e-9:
                    self.stop_reason = self.stop_reason or "duration"
                    break
                self._poll()
                if pending_signal() is not None:
                    self.stop_reason = f"interrupt ({pending_signal()})"
                    break
                if self._stop_requested:
                    break
                # On the grid k·CHUNK_S, so that times do not drift by rounding.
                t_next = CHUNK_S * (np.floor(self.time / CHUNK_S + 1e-6) + 1.0)
                if duration_s is not None:
                    t_next = min(t_next, duration_s)
                self.simulator.AdvanceTo(t_next)
                status = run_status(self.handles, self.context)
                if not status.completed:  # the safety monitor stopped the arm
                    self.stop_reason = f"tripped at t = {status.time_s:.3f} s: {status.reason}"
                    break
                sample = self._sample(self._chunk_peak_and_clear_logs())
                self.samples.append(sample)
                self._update_scene(sample)
                self._readouts(sample)
                if on_step is not None:
                    on_step(self)
                if self._stop_requested:
                    break
        except KeyboardInterrupt:
            self.stop_reason = "interrupt"
        if self.samples:
            self._readouts(self.samples[-1], force=True)
        return self.result(time.perf_counter() - wall_start)
