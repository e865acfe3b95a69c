"""Runs that never lie: an --out folder appears whole, says how its run ended, and an earlier
run is never mixed with a new one.

Signals are sent to a real `nsimp-drake` process (a subprocess), mid-simulation and
mid-write; everything else runs in-process.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from nsimp_drake.cli import main
from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.experiments.run_output import atomic_file
from nsimp_drake.experiments.run_status import RunStatus, exit_code, experiment_exit_code
from nsimp_drake.plant.external_force_disturbance import ExternalForceDisturbance

REPO = Path(__file__).resolve().parents[1]
COLLISION = REPO / "diagrams" / "collision.yaml"
RUN_FILES = {"scenario.yaml", "log.npz", "metrics.json", "recording.html", "position_error.png",
             "orientation_error.png", "joint_torques.png", "nullspace.png", "overview.png"}


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _no_leftovers(parent: Path) -> None:
    """No temporary file or staging folder is left anywhere under `parent`."""
    leftovers = [p for p in parent.rglob("*") if ".partial-" in p.name or ".old-" in p.name
                 or p.name.endswith(".tmp")]
    assert not leftovers


def test_a_rerun_is_refused_and_the_earlier_run_stays_byte_identical(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(COLLISION), "--out", str(out), "--duration", "0.3", "--graphviz"]) == 0
    first = _files(out)
    assert set(first) == RUN_FILES | {"diagram.dot"}
    capsys.readouterr()
    assert main(["run", str(COLLISION), "--out", str(out), "--duration", "0.2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds an earlier run; give --overwrite" in err[0]
    assert _files(out) == first
    # A rerun that is refused for its scenario leaves the earlier run alone as well.
    assert main(["run", str(COLLISION), "--out", str(out), "--overwrite", "--set",
                 "plant: {time_step_s: -1}"]) == 2
    assert _files(out) == first
    # --overwrite replaces it wholly: no diagram.dot from the first run stays behind.
    assert main(["run", str(COLLISION), "--out", str(out), "--duration", "0.2", "--overwrite"]) == 0
    second = _files(out)
    assert set(second) == RUN_FILES
    assert RunLog.load_npz(out / "log.npz").t[-1] == pytest.approx(0.2)
    _no_leftovers(tmp_path)


def test_a_run_that_raises_keeps_its_log_up_to_the_failure(tmp_path, capsys, monkeypatch):
    original = ExternalForceDisturbance._CalcTauExt

    def fails_at_a_quarter_second(self, context, output):
        if context.get_time() >= 0.25:
            raise RuntimeError("sensor cable cut\nsecond line")
        original(self, context, output)

    monkeypatch.setattr(ExternalForceDisturbance, "_CalcTauExt", fails_at_a_quarter_second)
    out = tmp_path / "out"
    assert main(["run", str(COLLISION), "--out", str(out), "--duration", "1"]) == 4
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "run failed at t = 0.25" in err[0] and "sensor cable cut" in err[0]
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "failed"
    assert metrics["status_reason"] == "RuntimeError: sensor cable cut"
    assert metrics["status_time_s"] == pytest.approx(0.25, abs=1e-3)
    log = RunLog.load_npz(out / "log.npz")
    assert log.status.state == "failed"
    assert 0.24 <= log.t[-1] < 0.25 + 1e-9
    assert np.all(np.isfinite(log.q))
    # metrics_start_s is 0.5 s: a window the run never reached has no value; the rest do.
    assert metrics["rms_position_error_m"] is None
    assert metrics["max_joint_torque_Nm"] == pytest.approx(np.abs(log.tau).max())
    assert (out / "recording.html").is_file()  # the partial run is replayed too
    _no_leftovers(tmp_path)


def test_atomic_file_leaves_nothing_when_the_write_is_cut(tmp_path):
    target = tmp_path / "log.npz"
    with pytest.raises(KeyboardInterrupt), atomic_file(target) as path:
        path.write_bytes(b"half a file")
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def _start(args: list[str], tmp_path: Path) -> subprocess.Popen:
    # A process group of its own, so that a signal to the group reaches it and its workers only.
    return subprocess.Popen([sys.executable, "-m", "nsimp_drake.cli", *args], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _wait_for(process: subprocess.Popen, start: str) -> None:
    for line in process.stdout:
        if line.startswith(start):
            return
    raise AssertionError(f"never printed {start!r}: {process.stderr.read()}")


def _wait_for_busy_workers(process: subprocess.Popen, count: int = 2, cpu_s: float = 6.0,
                           timeout_s: float = 300.0) -> None:
    """Waits until `count` processes of the command's group (its Dask workers) have each used
    `cpu_s` of CPU: past their start-up, their runs are under way, whatever the load."""
    ticks = os.sysconf("SC_CLK_TCK")
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        busy = 0
        for entry in Path("/proc").iterdir():
            if not entry.name.isdigit() or int(entry.name) == process.pid:
                continue
            try:  # after the command's name: state, ppid, pgrp, ..., utime (11), stime (12)
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[2]) == process.pid and (int(fields[11]) + int(fields[12])) / ticks >= cpu_s:
                busy += 1
        if busy >= count:
            return
        time.sleep(0.2)
    raise AssertionError(f"the workers never got busy: {process.stderr.read()}")


SIGNALS = [(signal.SIGINT, 130), (signal.SIGTERM, 143)]


@pytest.mark.parametrize("sent, code", SIGNALS, ids=["SIGINT", "SIGTERM"])
def test_a_signal_mid_simulation_saves_the_log_so_far(sent, code, tmp_path):
    out = tmp_path / "out"
    process = _start(["run", str(COLLISION), "--out", str(out), "--duration", "30"], tmp_path)
    _wait_for(process, "simulating")
    time.sleep(1.5)
    process.send_signal(sent)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == code, stderr
    assert "Traceback" not in stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "interrupted"
    assert metrics["status_signal"] == sent.name
    log = RunLog.load_npz(out / "log.npz")
    assert log.status.signal == sent.name
    assert 0.1 < log.t[-1] < 30.0
    assert metrics["status_time_s"] == pytest.approx(log.t[-1], abs=2e-3)
    assert set(os.listdir(out)) == {"scenario.yaml", "log.npz", "metrics.json"}
    _no_leftovers(tmp_path)


@pytest.mark.parametrize("sent, code", SIGNALS, ids=["SIGINT", "SIGTERM"])
def test_a_signal_mid_write_leaves_no_half_file(sent, code, tmp_path):
    out = tmp_path / "out"
    process = _start(["run", str(COLLISION), "--out", str(out), "--duration", "1.5"], tmp_path)
    _wait_for(process, "writing")
    process.send_signal(sent)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == code, stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "interrupted" and metrics["status_signal"] == sent.name
    assert "while writing" in metrics["status_reason"]
    log = RunLog.load_npz(out / "log.npz")  # whole: the simulation had ended
    assert log.t[-1] == pytest.approx(1.5) and log.status.state == "interrupted"
    # The plots and replay are dropped whole, never left half-written.
    assert set(os.listdir(out)) == {"scenario.yaml", "log.npz", "metrics.json"}
    _no_leftovers(tmp_path)


@pytest.mark.parametrize("sent, code, group", [(signal.SIGINT, 130, True), (signal.SIGTERM, 143, False)],
                         ids=["Ctrl-C to every process", "SIGTERM to the command"])
def test_an_interrupted_comparison_marks_its_runs_and_writes_its_tables(sent, code, group,
                                                                         tmp_path):
    """Its workers (Dask, two processes) stop their runs, the rest are marked not started."""
    diagrams = REPO / "diagrams"
    comparison = tmp_path / "comparison.yaml"
    comparison.write_text(f"name: interrupted\ntracking_scenario: {diagrams / 'seed_benchmark.yaml'}\n"
                          f"collision_scenario: {diagrams / 'collision.yaml'}\n"
                          f"push_scenario: {diagrams / 'nullspace_push.yaml'}\n"
                          "variants: [{name: ours}, {name: 'off', controller: "
                          "!NullSpaceImpedanceConfig {estimator: 'off'}}]\n"
                          "conditions: [{name: nominal}]\nworkers: 2\n")
    out = tmp_path / "out"
    process = _start(["compare", str(comparison), "--out", str(out), "--duration", "40",
                      "--no-replays"], tmp_path)
    _wait_for(process, "6 runs on 2 worker(s)")
    _wait_for_busy_workers(process)
    if group:  # as Ctrl-C in a terminal does: the workers get it too
        os.killpg(process.pid, sent)
    else:
        process.send_signal(sent)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == code, stderr
    assert "runs did not complete (interrupted); the tables mark them" in stderr
    states, reasons = {}, []
    for variant in ("ours", "off"):
        for task in ("tracking", "collision", "push"):
            metrics = json.loads((out / "nominal" / variant / task / "metrics.json").read_text())
            states[variant, task] = metrics["status"]
            reasons.append(metrics["status_reason"])
            if (out / "nominal" / variant / task / "log.npz").is_file():
                assert RunLog.load_npz(out / "nominal" / variant / task / "log.npz").t[-1] < 40
    assert set(states.values()) == {"interrupted"}
    # Both workers were running a tracking run: each stopped it and kept its log.
    assert reasons.count(f"stopped by {sent.name}") == 2
    assert reasons.count(f"not started: {sent.name}") == 4
    table = (out / "comparison.md").read_text()
    assert "(interrupted)" in table
    _no_leftovers(tmp_path)


def test_exit_codes_of_one_run_and_of_a_command_of_many():
    """A single run that trips exits 3; for compare and sweep a trip is a measured outcome
    (exit 0), a failure exits 4 and an interrupt 130/143, whatever else happened."""
    tripped, failed = RunStatus("tripped", "joint 4 beyond its velocity limit"), RunStatus("failed")
    assert exit_code(tripped) == 3 and exit_code(failed) == 4
    assert experiment_exit_code([RunStatus(), tripped]) == 0
    assert experiment_exit_code([tripped, failed, RunStatus()]) == 4
    assert experiment_exit_code([failed, RunStatus("interrupted", signal="SIGTERM")]) == 143
    assert experiment_exit_code([]) == 0
