"""nsimp_drake: task-space tracking with null-space impedance for redundant arms, on Drake.

The public API. Subpackages, lowest first (a layer imports only layers below it):

- `validation`: one way to check a field and to say what is wrong with it;
- `control`: the math (null-space basis, orientation error, gains, the laws);
- `arms`: model files, `ArmDynamics`, payloads, the per-arm data;
- `controllers`, `plant`, `tasks`: Drake systems for the controllers, the simulated arm's
  effects and disturbances, and the desired motion;
- `experiments`: scenarios, the diagram, simulation, logs, metrics, the comparison;
- `viz`: plots, replays and the live inspection; `cli` on top.

Typical use::

    import nsimp_drake as ns
    scenario = ns.load_scenario("diagrams/seed_benchmark.yaml")
    log, handles = ns.simulate(scenario)
    print(ns.compute_metrics(log, scenario.metrics_start_s)["rms_position_error_m"])
"""

from nsimp_drake.arms.arm import Arm, JointLimits
from nsimp_drake.arms.config import ArmModelFile, ArmPreset, load_arm
from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.arms.model_file import make_arm_model_plant
from nsimp_drake.arms.payload import PayloadConfig
from nsimp_drake.cli import main
from nsimp_drake.control.gains import NullSpaceImpedanceGains
from nsimp_drake.control.law import ControlStep, NullSpaceImpedanceLaw, TaskReference
from nsimp_drake.control.limits import ControllerLimitsConfig
from nsimp_drake.control.model_terms import DynamicsTerms, linear_first
from nsimp_drake.control.nullspace import NullSpaceBasis
from nsimp_drake.control.orientation import orientation_error
from nsimp_drake.control.safety import SafetyMonitorConfig
from nsimp_drake.control.singularity import SingularityDamping
from nsimp_drake.controllers.configs import NullSpaceImpedanceConfig
from nsimp_drake.controllers.null_space_impedance_controller import (
    NullSpaceImpedanceController,
)
from nsimp_drake.experiments.comparison import load_comparison, run_comparison
from nsimp_drake.experiments.diagram import DiagramHandles, make_diagram
from nsimp_drake.experiments.metrics import compute_metrics, write_metrics_json
from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.experiments.scenario import Scenario, load_scenario
from nsimp_drake.experiments.simulation import simulate
from nsimp_drake.tasks.reachability import PathChecksConfig
from nsimp_drake.validation import FieldError
from nsimp_drake.viz.browser import (
    browser_unavailable_reason,
    image_stats,
    open_recording,
)
from nsimp_drake.viz.inspect import (
    add_inspect_arguments,
    run_inspect,
    run_inspect_from_args,
)
from nsimp_drake.viz.plotting import plot_run
from nsimp_drake.viz.replay import write_recording_html

__version__ = "0.1.0"

__all__ = [
    "Arm",
    "ArmDynamics",
    "ArmModelFile",
    "ArmPreset",
    "ControlStep",
    "ControllerLimitsConfig",
    "DiagramHandles",
    "DynamicsTerms",
    "FieldError",
    "JointLimits",
    "NullSpaceBasis",
    "NullSpaceImpedanceConfig",
    "NullSpaceImpedanceController",
    "NullSpaceImpedanceGains",
    "NullSpaceImpedanceLaw",
    "PathChecksConfig",
    "PayloadConfig",
    "RunLog",
    "SafetyMonitorConfig",
    "Scenario",
    "SingularityDamping",
    "TaskReference",
    "add_inspect_arguments",
    "browser_unavailable_reason",
    "compute_metrics",
    "image_stats",
    "linear_first",
    "load_arm",
    "load_comparison",
    "load_scenario",
    "main",
    "make_arm_model_plant",
    "make_diagram",
    "open_recording",
    "orientation_error",
    "plot_run",
    "run_comparison",
    "run_inspect",
    "run_inspect_from_args",
    "simulate",
    "write_metrics_json",
    "write_recording_html",
]
