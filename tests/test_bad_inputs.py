"""Every user mistake gets one line on stderr, naming where and what, exit 2, and no files.

Each case runs the command line in-process (`main([...])`) from a folder of its own, and
checks: exit code 2; exactly one line on stderr, holding the expected text (the file or
option, the line, the field's YAML path); no traceback; nothing written, anywhere in that
folder. `tests/print_bad_input_table.py` prints the table of these cases and their lines.
"""

from __future__ import annotations

import errno
import os
import shlex
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from nsimp_drake.cli import main
from nsimp_drake.experiments.run_log import RunLog

REPO = Path(__file__).resolve().parents[1]
DIAGRAMS = REPO / "diagrams"

# A short scenario that runs: the hand holds still for half a second.
BASE = "name: bad_input\nduration_s: 0.5\nmetrics_start_s: 0.1\ntrajectory: !HoldPoseConfig {}\n"
COMPARISON = f"""name: bad_input
tracking_scenario: {DIAGRAMS / "seed_benchmark.yaml"}
collision_scenario: {DIAGRAMS / "collision.yaml"}
push_scenario: {DIAGRAMS / "nullspace_push.yaml"}
workers: 1
"""
VARIANTS = "variants: [{name: ours, label: ours}]\nconditions: [{name: nominal}]\n"
SWEEP = f"""name: bad_input
bases: [{{scenario: {DIAGRAMS / "nullspace_push.yaml"}, label: push}}]
runs: !Grid {{axes: [{{field: controller.gains.K_q, values: [5.0, 10.0]}}]}}
batch_size: 1
"""


@dataclass
class Case:
    """One bad input: the command line (`{bad}`, `{out}`, `{dir}` are filled in), the file
    `bad.yaml` it reads, and the texts its one line on stderr must hold."""

    id: str
    args: str
    yaml: str | bytes | None = None
    expect: tuple[str, ...] = ()
    setup: str = ""  # what the case prepares: "out_file", "out_other", "out_run", "disk_full"
    extra_files: dict[str, str] = field(default_factory=dict)


def run_case(case: Case, folder: Path) -> int:
    """Prepares the empty `folder` for `case` and runs its command line; returns the exit code."""
    bad = folder / "bad.yaml"
    if case.yaml is not None:
        (bad.write_bytes if isinstance(case.yaml, bytes) else bad.write_text)(case.yaml)
    for name, text in case.extra_files.items():
        (folder / name).write_text(text)
    out = folder / "out"
    if case.setup == "out_file":
        out.write_text("not a folder\n")
    elif case.setup == "out_other":
        out.mkdir()
        (out / "notes.txt").write_text("mine\n")
    elif case.setup == "out_run":
        out.mkdir()
        (out / "metrics.json").write_text("{}\n")
    try:
        args = case.args.replace("{bad}", str(bad)).replace("{out}", str(out))
        return main(shlex.split(args.replace("{dir}", str(folder))))
    except SystemExit as exit_:  # argparse's refusals
        return exit_.code


def _cmp(text: str) -> str:
    return COMPARISON + text


R = "run {bad} --out {out}"
C = "compare {bad} --out {out} --no-replays"
I = "inspect {bad} --realtime-rate 0 --duration 0.01"
B = BASE

CASES = [
    # The file itself.
    Case("missing_file", "run {dir}/nope.yaml --out {out}",
         expect=("scenario must be a readable YAML file", "nope.yaml", "no such file")),
    Case("directory_as_file", "run {dir} --out {out}", expect=("scenario must be", "a directory")),
    Case("not_utf8", R, b"name: \xff\xfe\n", ("scenario must be", "not UTF-8 text")),
    Case("empty_file", R, "", ("bad.yaml: the document must be a mapping of Scenario fields",)),
    Case("list_at_top", R, "- 1\n- 2\n", ("bad.yaml:1:1: the document must be a mapping",)),
    Case("scalar_at_top", R, "hello\n", ("bad.yaml:1:1: the document must be a mapping",)),
    # YAML syntax, with line and column.
    Case("unclosed_list", R, B + "q0: [0, 1\n", ("bad.yaml:6:1: YAML syntax error",)),
    Case("bad_indentation", R, "duration_s: 1\n  x: 2\n", ("bad.yaml:2:4: YAML syntax error",
                                                           "mapping values are not allowed")),
    Case("tab_indent", R, "duration_s:\t1\n", ("bad.yaml:1:12: YAML syntax error",)),
    Case("unclosed_quote", R, "name: 'abc\n", ("bad.yaml:2:1: YAML syntax error",)),
    Case("two_documents", R, "name: a\n---\nname: b\n", ("bad.yaml:2:1: YAML syntax error",)),
    Case("duplicate_key", R, B + "duration_s: 2\n",
         ("bad.yaml:5:1: duration_s must be given once", "lines 2 and 5")),
    # Wrong types, named by their YAML path.
    Case("text_for_number", R, B + "plant: {time_step_s: abc}\n",
         ("bad.yaml:5:22: plant.time_step_s must be a number, got abc",)),
    Case("list_for_number", R, "duration_s: [1, 2]\n",
         ("bad.yaml:1:13: duration_s must be a number, got a list",)),
    Case("mapping_for_number", R, "duration_s: {a: 1}\n", ("duration_s must be a number, got a mapping",)),
    Case("bool_for_number", R, "duration_s: true\n", ("duration_s must be a number, got true",)),
    Case("null_for_number", R, "duration_s:\n", ("duration_s must be a number, got null",)),
    Case("scalar_for_list", R, B + "q0: 1.0\n", ("bad.yaml:5:5: q0 must be a list of numbers, got 1.0",)),
    Case("text_in_list", R, B + "q0: [a, 0, 0, 0, 0, 0, 0]\n", ("bad.yaml:5:6: q0[0] must be a number, got a",)),
    Case("mapping_for_list", R, B + "q0: {a: 1}\n", ("q0 must be a list of numbers, got a mapping",)),
    Case("number_for_text", R, "name: 3\n", ("bad.yaml:1:7: name must be a string, got 3", "quote it")),
    Case("off_unquoted", R, B + "controller: {estimator: off}\n",
         ("bad.yaml:5:25: controller.estimator must be a string, got off", "quote it, 'off'")),
    Case("text_in_gain", R, B + "controller: {gains: {K_p: [abc]}}\n",
         ("controller.gains.K_p[0] must be a number, got abc",)),
    Case("scalar_for_gain_list", R, B + "controller: {gains: {K_p: 500}}\n",
         ("controller.gains.K_p must be a list of numbers, got 500",)),
    Case("scalar_for_mapping", R, B + "plant: 3\n", ("plant must be a mapping of PlantConfig fields",)),
    Case("list_for_mapping", R, B + "plant: [1]\n", ("plant must be a mapping of PlantConfig fields",)),
    Case("unknown_tag", R, "trajectory: !Nope {}\n",
         ("bad.yaml:1:13: trajectory must be one of !WaypointTrajectoryConfig", "!Nope (unknown tag)")),
    Case("scalar_for_tagged", R, "trajectory: 3\n", ("trajectory must be one of !WaypointTrajectoryConfig",)),
    Case("tag_where_none_goes", R, B + "plant: !PlantConfig {}\n", ("plant must be", "with no tag")),
    Case("mapping_for_disturbance_list", R, B + "disturbances: !ForcePulse {}\n",
         ("disturbances must be a list of items",)),
    Case("unknown_disturbance_tag", R, B + "disturbances: [!Bogus {}]\n",
         ("disturbances[0] must be one of !ForcePulse", "!Bogus")),
    Case("text_for_force", R, B + "disturbances: [!ForcePulse {force_W: abc}]\n",
         ("disturbances[0].force_W must be a list of numbers, got abc",)),
    Case("unknown_key", R, B + "durations: 1\n", ("bad.yaml:5:1: durations must be one of the fields",)),
    Case("unknown_nested_key", R, B + "plant: {foo: 1}\n",
         ("plant.foo must be one of the fields time_step_s, payload",)),
    Case("unknown_key_in_tagged", R, B + "disturbances: [!ForcePulse {strength: 1}]\n",
         ("disturbances[0].strength must be one of the fields",)),
    Case("simulator_type", R, B + "simulator: {max_step_size: abc}\n",
         ("simulator.max_step_size must be a number",)),
    Case("simulator_unknown_key", R, B + "simulator: {foo: 1}\n", ("simulator.foo must be one of the fields",)),
    # Values out of range, and what Drake would assert on.
    Case("negative_duration", R, "duration_s: -1\n", ("bad.yaml:1:13: duration_s must be a number > 0 [s], got -1.0",)),
    Case("zero_duration", R, "duration_s: 0\n", ("duration_s must be a number > 0 [s], got 0",)),
    Case("nan_duration", R, "duration_s: .nan\n", ("duration_s must be a number > 0 [s], got nan",)),
    Case("infinite_duration", R, "duration_s: .inf\n", ("duration_s must be a number > 0 [s], got inf",)),
    Case("metrics_start_after_end", R, B.replace("metrics_start_s: 0.1", "metrics_start_s: 5"),
         ("bad.yaml:3:18: metrics_start_s must be a number in [0, 0.5) [s], got 5",)),
    Case("negative_time_step", R, B + "plant: {time_step_s: -0.001}\n",
         ("bad.yaml:5:22: plant.time_step_s must be a number > 0 [s], got -0.001",)),
    Case("zero_time_step", R, B + "plant: {time_step_s: 0}\n", ("plant.time_step_s must be a number > 0",)),
    Case("two_entry_p_FE_F", R, B + "p_FE_F: [0, 0]\n",
         ("bad.yaml:5:9: p_FE_F must be a list of 3 finite numbers [m], got [0.0, 0.0]",)),
    Case("nan_in_p_FE_F", R, B + "p_FE_F: [0, 0, .nan]\n", ("bad.yaml:5:16: p_FE_F[2] must be a finite number [m], got nan",)),
    Case("six_entry_q0", R, B + "q0: [0, 0.6, 0, -1.4, 0, 1.1]\n", ("q0 must be a list of 7 finite numbers",)),
    Case("q0_beyond_limit", R, B + "q0: [0, 2.5, 0, -1.4, 0, 1.1, 0]\n",
         ("bad.yaml:5:9: q0[1] must be a number in [-2.0944, 2.0944] [rad], got 2.5",)),
    Case("q0_singular_zero", R, B + "q0: [0, 0, 0, 0, 0, 0, 0]\n",
         ("bad.yaml:5:5: q0 must be a configuration where the task Jacobian J has full rank",
          "σ_min(J) = ")),
    Case("q0_singular_straight_elbow", R, B + "q0: [0.3, 0.5, 0.2, 0, 0.1, 0.4, 0]\n",
         ("q0 must be a configuration where the task Jacobian J has full rank", "σ_min(J) = ")),
    Case("q_desired_size", R, B + "q_desired: [0, 0]\n", ("q_desired must be a list of 7",)),
    Case("negative_gain", R, B + "controller: {gains: {K_q: [-1]}}\n", ("controller.gains.K_q",)),
    Case("gain_size", R, B + "controller: {gains: {D_p: [30, 30]}}\n",
         ("controller.gains.D_p must be a list of 1 or 3",)),
    Case("unknown_estimator", R, B + "controller: {estimator: kalman}\n",
         ("bad.yaml:5:25: controller.estimator must be one of",)),
    Case("period_mismatch", R, B + "controller: {period_s: 0.002}\n",
         ("controller.period_s must be equal to plant.time_step_s",)),
    Case("negative_payload", R, B + "plant: {payload: {mass_kg: -2}}\n", ("plant.payload.mass_kg must be",)),
    Case("force_on_world", R, B + "disturbances: [!ForcePulse {body: world, start_s: 0.1}]\n",
         ("bad.yaml:5:35: disturbances[0].body must be a body of the arm that can move", "got 'world'")),
    Case("force_on_welded_base", R, B + "disturbances: [!ForcePulse {body: iiwa_link_0, start_s: 0.1}]\n",
         ("disturbances[0].body must be a body of the arm that can move", "got 'iiwa_link_0'")),
    Case("force_on_missing_body", R, B + "disturbances: [!ForcePulse {body: nope, start_s: 0.1}]\n",
         ("disturbances[0].body must be a body of the arm",)),
    Case("disturbance_after_the_end", R, B + "disturbances: [!ForcePulse {start_s: 3}]\n",
         ("bad.yaml:5:38: disturbances[0].start_s must be a number in [0, 0.5)", "got 3.0")),
    Case("disturbance_before_the_start", R, B + "disturbances: [!ForcePulse {start_s: -1}]\n",
         ("disturbances[0].start_s must be a number >= 0",)),
    Case("zero_length_disturbance", R, B + "disturbances: [!ForcePulse {start_s: 0.1, duration_s: 0}]\n",
         ("disturbances[0].duration_s must be a number > 0",)),
    Case("same_disturbance_names", R, B + "disturbances: [!ForcePulse {start_s: 0.1}, "
         "!ForcePulse {start_s: 0.2}]\n", ("disturbances must be a list with distinct names",)),
    Case("nullspace_push_size", R, B + "disturbances: [!NullSpaceTorque {acceleration: [1, 2], "
         "start_s: 0.1, duration_s: 0.2, ramp_s: 0}]\n",
         ("disturbances[0].acceleration must be a list of 1",)),
    Case("long_ramp", R, B + "disturbances: [!NullSpaceTorque {start_s: 0.1, duration_s: 0.2, "
         "ramp_s: 0.15}]\n", ("disturbances[0].ramp_s must be",)),
    Case("joint_load_size", R, B + "disturbances: [!JointTorque {tau_ext: [1, 2]}]\n",
         ("disturbances[0].tau_ext must be a list of 7",)),
    Case("unreachable_target", R, B.replace("!HoldPoseConfig {}", "!HoldPoseConfig {position_offset_W: [1.5, 0, 0]}"),
         ("trajectory must be a path of poses the arm reaches within its joint limits", "unreachable")),
    Case("negative_realtime_rate", R, B + "simulator: {target_realtime_rate: -1}\n",
         ("simulator.target_realtime_rate must be",)),
    # --set: blamed on --set, with its line and column.
    Case("set_syntax", R + " --set 'duration_s: [1'", B, ("--set:1:15: YAML syntax error",)),
    Case("set_type", R + " --set 'duration_s: abc'", B, ("--set:1:13: duration_s must be a number, got abc",)),
    Case("set_off_unquoted", R + " --set 'controller: {estimator: off}'", B,
         ("--set:1:25: controller.estimator must be a string, got off", "quote it")),
    Case("set_value", R + " --set 'plant: {time_step_s: -1}'", B,
         ("--set:1:22: plant.time_step_s must be a number > 0",)),
    Case("set_unknown_key", R + " --set 'foo: 1'", B, ("--set:1:1: foo must be one of the fields",)),
    Case("set_list", R + " --set '[1, 2]'", B, ("--set:1:1: the document must be a mapping",)),
    Case("set_singular_q0", R + " --set 'q0: [0, 0, 0, 0, 0, 0, 0]'", B,
         ("--set:1:5: q0 must be a configuration where the task Jacobian J has full rank",)),
    Case("set_force_on_world", R + " --set 'disturbances: [!ForcePulse {body: world, start_s: 0.1}]'", B,
         ("--set:1:35: disturbances[0].body must be a body of the arm that can move",)),
    Case("file_error_not_blamed_on_set", R + " --set 'duration_s: 0.4'", B + "plant: {time_step_s: -1}\n",
         ("bad.yaml:5:22: plant.time_step_s must be",)),
    # Options.
    Case("negative_duration_option", R + " --duration -1", B, ("--duration must be a number > 0 [s], got -1.0",)),
    Case("nan_duration_option", R + " --duration nan", B, ("--duration must be a number > 0 [s], got nan",)),
    Case("text_duration_option", R + " --duration abc", B, ("argument --duration: invalid float value: 'abc'",)),
    Case("missing_out", "run {bad}", B, ("the following arguments are required: --out",)),
    Case("unknown_option", R + " --bogus", B, ("unrecognized arguments: --bogus",)),
    Case("out_is_a_file", R, B, ("--out must be a new folder", "(an existing file)"), setup="out_file"),
    Case("out_under_a_file", "run {bad} --out {out}/inner", B, ("--out must be a new folder", "is a file"),
         setup="out_file"),
    Case("out_read_only", "run {bad} --out /proc/nsimp_drake_test/out", B,
         ("--out must be a folder that can be written", "cannot write in /proc")),
    Case("out_holds_other_files", R + " --overwrite", B, ("--out must be", "holds files that are not a run"),
         setup="out_other"),
    Case("out_holds_an_earlier_run", R, B, ("--out must be", "holds an earlier run; give --overwrite"),
         setup="out_run"),
    Case("out_disk_full", R, B, ("--out must be a folder that can be written", "No space left on device",
                                 "nothing was kept"), setup="disk_full"),
    # compare: names that become folders, and every run's scenario, before anything runs.
    Case("variant_path_traversal", C, _cmp("variants: [{name: ../../x}]\nconditions: [{name: nominal}]\n"),
         ("bad.yaml:6:19: variants[0].name must be a name of letters, digits", "got '../../x'")),
    Case("condition_with_slash", C, _cmp("variants: [{name: ours}]\nconditions: [{name: a/b}]\n"),
         ("conditions[0].name must be a name of letters",)),
    Case("variant_dot", C, _cmp("variants: [{name: .}]\nconditions: [{name: nominal}]\n"),
         ("variants[0].name must be a name", "got '.'")),
    Case("variant_dot_dot", C, _cmp("variants: [{name: ..}]\nconditions: [{name: nominal}]\n"),
         ("variants[0].name must be a name", "got '..'")),
    Case("variant_empty_name", C, _cmp("variants: [{name: ''}]\nconditions: [{name: nominal}]\n"),
         ("variants[0].name must be a name",)),
    Case("same_variant_names", C, _cmp("variants: [{name: a}, {name: a}]\nconditions: [{name: n}]\n"),
         ("variants must be a list with distinct names",)),
    Case("zero_workers", C, _cmp(VARIANTS).replace("workers: 1", "workers: 0"),
         ("workers must be an integer >= 1",)),
    Case("negative_workers_option", C + " --workers -1", _cmp(VARIANTS),
         ("--workers must be an integer >= 0",)),
    Case("missing_task_file", C, _cmp(VARIANTS).replace(str(DIAGRAMS / "collision.yaml"), "nope.yaml"),
         ("collision_scenario must be a readable YAML file", "no such file")),
    Case("negative_compare_duration", C + " --duration -1", _cmp(VARIANTS), ("--duration must be a number > 0",)),
    Case("bad_gain_in_variant", C, _cmp("variants: [{name: a, controller: !NullSpaceImpedanceConfig "
                                        "{gains: {K_q: [-1]}}}]\nconditions: [{name: n}]\n"),
         ("bad.yaml:6:", "variants[0].controller.gains.K_q")),
    Case("bad_payload_in_condition", C, _cmp("variants: [{name: a}]\nconditions: [{name: n, payload: "
                                             "{mass_kg: -1}}]\n"),
         ("bad.yaml:7:", "conditions[0].payload.mass_kg must be")),
    Case("unknown_key_in_comparison", C, _cmp(VARIANTS + "foo: 1\n"), ("bad.yaml:8:1: foo must be one of the fields",)),
    Case("compare_out_holds_an_earlier_run", C, _cmp(VARIANTS), ("--out must be", "holds an earlier run"),
         setup="out_run"),
    # sweep
    Case("sweep_missing_file", "sweep {dir}/nope.yaml --out {out}", None,
         ("sweep must be a readable YAML file", "no such file")),
    Case("sweep_unknown_key", "sweep {bad} --out {out}", SWEEP + "basez: []\n",
         ("bad.yaml:5:1: basez must be one of the fields",)),
    Case("sweep_text_for_number", "sweep {bad} --out {out}", SWEEP.replace("batch_size: 1", "batch_size: x"),
         ("bad.yaml:4:13: batch_size must be an integer, got x",)),
    Case("sweep_no_such_field", "sweep {bad} --out {out}", SWEEP.replace("controller.gains.K_q", "controller.gains.K_qq"),
         ("runs.axes.field", "controller.gains.K_qq")),
    Case("sweep_negative_limit", "sweep {bad} --out {out} --limit -1", SWEEP,
         ("--limit must be an integer >= 0",)),
    Case("sweep_negative_workers", "sweep {bad} --out {out} --workers -1", SWEEP,
         ("--workers must be an integer >= 0",)),
    # inspect
    Case("inspect_missing_file", "inspect {dir}/nope.yaml", None, ("scenario must be a readable YAML file",)),
    Case("inspect_negative_duration", "inspect {bad} --duration -1", B, ("--duration must be a number > 0",)),
    Case("inspect_baseline_controller", I, B + "controller: !JointPidConfig {}\n",
         ("controller must be !NullSpaceImpedanceConfig {...}", "got !JointPidConfig")),
    Case("inspect_negative_realtime_rate", "inspect {bad} --realtime-rate -1 --duration 0.01", B,
         ("--realtime-rate must be a number >= 0",)),
    Case("inspect_singular_q0", I, B + "q0: [0, 0, 0, 0, 0, 0, 0]\n",
         ("bad.yaml:5:5: q0 must be a configuration where the task Jacobian J has full rank",)),
]
assert len({case.id for case in CASES}) == len(CASES)


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else b"<dir>")
            for p in sorted(folder.rglob("*"))}


def full_disk_save(log: RunLog, path) -> None:
    """RunLog.save_npz on a full disk: a truncated file, then ENOSPC."""
    Path(path).write_bytes(b"\0" * 100)
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))


@pytest.fixture
def disk_full(monkeypatch):
    """Writing log.npz fails as on a full disk (after the run, the costliest moment)."""
    monkeypatch.setattr(RunLog, "save_npz", full_disk_save)


@pytest.mark.parametrize("case", CASES, ids=[case.id for case in CASES])
def test_bad_input_is_refused_in_one_line(case, tmp_path, capsys, request):
    if case.setup == "disk_full":
        request.getfixturevalue("disk_full")
    folder = tmp_path / "case"
    folder.mkdir()
    code = run_case(case, folder)
    streams = capsys.readouterr()
    err = streams.err
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err and "Traceback" not in streams.out
    assert lines[0].startswith("nsimp-drake"), lines[0]
    for text in case.expect:
        assert text in lines[0], lines[0]
    prepared = _prepared(case, folder)
    assert _tree(folder) == prepared, "something was written"


def _prepared(case: Case, folder: Path) -> dict[str, bytes]:
    """The folder as the case prepared it (what must still be there, and nothing else)."""
    expected = {}
    if case.yaml is not None:
        expected["bad.yaml"] = (case.yaml if isinstance(case.yaml, bytes)
                                else case.yaml.encode("utf-8"))
    expected.update({name: text.encode() for name, text in case.extra_files.items()})
    if case.setup == "out_file":
        expected["out"] = b"not a folder\n"
    elif case.setup == "out_other":
        expected.update({"out": b"<dir>", "out/notes.txt": b"mine\n"})
    elif case.setup == "out_run":
        expected.update({"out": b"<dir>", "out/metrics.json": b"{}\n"})
    return expected


def test_there_are_sixty_cases_or_more():
    assert len(CASES) >= 60


def test_debug_shows_the_traceback(tmp_path, capsys):
    (tmp_path / "bad.yaml").write_text("duration_s: abc\n")
    assert main(["run", str(tmp_path / "bad.yaml"), "--out", str(tmp_path / "out"), "--debug"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and err.strip().splitlines()[-1].endswith("got abc")
    assert main(["--debug", "run", str(tmp_path / "bad.yaml"), "--out", str(tmp_path / "out")]) == 2
    assert "Traceback" in capsys.readouterr().err
