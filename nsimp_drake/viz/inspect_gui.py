"""What `inspect` shows and records: the names and ranges of its Meshcat controls, the
samples it records per chunk, and the encoding of the GUI messages a test injects."""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

import numpy as np

from nsimp_drake.viz.meshcat_items import FORCES

__all__ = [
    "BUTTON_PUSH",
    "BUTTON_RESET",
    "BUTTON_STOP",
    "CHUNK_S",
    "READOUT_DEVIATION",
    "READOUT_NU",
    "SLIDER_D_Q",
    "SLIDER_K_Q",
    "SLIDER_PUSH_DURATION",
    "SLIDER_PUSH_FORCE",
    "TARGET_SLIDERS",
    "InspectResult",
    "InspectSample",
    "PushEvent",
    "gui_message",
]

# Simulated time between two looks at the GUI [s] (a multiple of the 1 ms control period).
CHUNK_S = 0.02

SLIDER_K_Q = "K_q [N m/rad]"
SLIDER_D_Q = "D_q [N m s/rad]"
SLIDER_PUSH_FORCE = "push force [N]"
SLIDER_PUSH_DURATION = "push duration [s]"
TARGET_SLIDERS = ("target x [m]", "target y [m]", "target z [m]",
                  "target roll [rad]", "target pitch [rad]", "target yaw [rad]")
READOUT_DEVIATION = "hand dev [mm]"
READOUT_NU = "|nu| [rad/s]"
BUTTON_PUSH = "Push elbow"
BUTTON_RESET = "Reset"
BUTTON_STOP = "Stop"

# (min, max, step) of each slider; the defaults are set in run_inspect.
K_Q_RANGE = (1.0, 400.0, 1.0)
D_Q_RANGE = (0.5, 60.0, 0.5)
PUSH_FORCE_RANGE = (0.0, 80.0, 1.0)
PUSH_DURATION_RANGE = (0.05, 2.0, 0.05)
TARGET_POSITION_RANGE = (-0.15, 0.15, 0.005)
TARGET_ROTATION_RANGE = (-0.5, 0.5, 0.01)
DEVIATION_READOUT_RANGE = (0.0, 50.0, 0.001)
NU_READOUT_RANGE = (0.0, 5.0, 0.0001)
DEFAULT_PUSH_FORCE_N = 40.0
DEFAULT_PUSH_DURATION_S = 0.5

GOAL_TRIAD = "/nsimp/goal"
PUSH_ARROW = f"{FORCES}/elbow_push"
READOUT_PERIOD_S = 0.1  # wall-clock time between two readout updates


@dataclass
class PushEvent:
    """One press of "Push elbow"."""

    start_s: float  # simulated time of the press [s]
    duration_s: float  # [s]
    force_W: np.ndarray  # (3,) [N], in W


@dataclass
class InspectSample:
    """The loop's state at the end of one chunk."""

    t: float  # simulated time [s]
    q: np.ndarray  # (n,) joint positions [rad]
    v: np.ndarray  # (n,) joint velocities [rad/s]
    p_WE: np.ndarray  # (3,) position of E [m]
    p_WE_desired: np.ndarray  # (3,) the (filtered) desired position [m]
    hand_deviation_m: float  # ‖p_d − p_e‖ now [m]
    hand_deviation_peak_m: float  # its largest value over the chunk, at the control rate [m]
    elbow_W: np.ndarray  # (3,) origin of the arm's elbow body [m]
    nu: np.ndarray  # (r,) null-space velocity [rad/s]
    K_q: np.ndarray  # (n,) diagonal of K_q in force [N m/rad]
    D_q: np.ndarray  # (n,) diagonal of D_q in force [N m s/rad]
    target_offset: np.ndarray  # (6,) commanded offset [m, m, m, rad, rad, rad]
    push_force_W: np.ndarray  # (3,) force of the push acting now (zero if none) [N]


@dataclass
class InspectResult:
    """What an inspect run did, sampled once per chunk (arrays have one row per sample)."""

    meshcat_url: str
    q0: np.ndarray
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    p_WE: np.ndarray
    p_WE_desired: np.ndarray
    hand_deviation_m: np.ndarray
    hand_deviation_peak_m: np.ndarray
    elbow_W: np.ndarray
    nu: np.ndarray
    K_q: np.ndarray
    D_q: np.ndarray
    target_offset: np.ndarray
    push_force_W: np.ndarray
    pushes: list[PushEvent] = field(default_factory=list)
    resets: list[float] = field(default_factory=list)  # simulated times of the resets [s]
    stop_reason: str = ""  # "duration", "stop button", "interrupt" or "session.stop()"
    wall_time_s: float = 0.0

    @property
    def pushing(self) -> np.ndarray:
        """(K,) whether a push acted at each sample."""
        return np.linalg.norm(self.push_force_W, axis=1) > 0.0

    @classmethod
    def from_samples(cls, samples: list[InspectSample], **kwargs) -> "InspectResult":
        def stack(name: str, width: int | None = None) -> np.ndarray:
            if samples:
                return np.array([getattr(s, name) for s in samples], float)
            return np.zeros((0,) if width is None else (0, width))

        n = len(kwargs["q0"])
        return cls(
            t=stack("t"), q=stack("q", n), v=stack("v", n), p_WE=stack("p_WE", 3),
            p_WE_desired=stack("p_WE_desired", 3), hand_deviation_m=stack("hand_deviation_m"),
            hand_deviation_peak_m=stack("hand_deviation_peak_m"), elbow_W=stack("elbow_W", 3),
            nu=stack("nu", 1), K_q=stack("K_q", n), D_q=stack("D_q", n),
            target_offset=stack("target_offset", 6), push_force_W=stack("push_force_W", 3),
            **kwargs,
        )


def gui_message(obj) -> bytes:
    """A minimal msgpack encoder for the small str → str/float maps of Meshcat's GUI messages."""
    if isinstance(obj, dict):
        if len(obj) >= 16:
            raise ValueError("map too long")
        return bytes([0x80 | len(obj)]) + b"".join(gui_message(k) + gui_message(v) for k, v in obj.items())
    if isinstance(obj, str):
        data = obj.encode("utf-8")
        if len(data) < 32:
            return bytes([0xA0 | len(data)]) + data
        if len(data) < 256:
            return bytes([0xD9, len(data)]) + data
        raise ValueError("string too long")
    if isinstance(obj, (float, int)):
        return b"\xcb" + struct.pack(">d", float(obj))
    raise TypeError(f"cannot encode {type(obj).__name__}")
