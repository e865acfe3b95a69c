"""The benchmark runs and reports what it says (its figures are printed, never asserted)."""

import json

import numpy as np
import pytest

from nsimp_drake.experiments.benchmark import format_tick_table, tick_benchmark
from nsimp_drake.experiments.benchmark_recording import record_law_inputs
from nsimp_drake.experiments.benchmark_scaling import (
    chain_law_inputs,
    scaling_benchmark,
)
from nsimp_drake.experiments.benchmark_ticks import TICK_KINDS, make_timers
from nsimp_drake.experiments.scenario import load_scenario

# No disturbance: the seed's pulse at 6 s would be after the end, which is refused.
SHORT = "{duration_s: 0.6, metrics_start_s: 0.1, disturbances: []}"


def test_records_one_input_per_tick_and_times_every_kind():
    recording = record_law_inputs(load_scenario("diagrams/seed_benchmark.yaml", SHORT), every=10)
    inputs = recording.inputs
    assert len(inputs) == 61  # ticks at 0, 1 ms, ..., 600 ms, every 10th kept
    np.testing.assert_allclose([x.t for x in inputs[:3]], [0.0, 0.01, 0.02])
    result = tick_benchmark(recording, rounds=1, clock="cpu")
    for kind in TICK_KINDS:
        figures = result[f"{kind}_tick_us"]
        assert 0.0 < figures["median"] <= figures["p90"] <= figures["p99"], kind
    assert result["ratio_law_to_drake"] == (result["law_tick_us"]["median"]
                                            / result["drake_inverse_dynamics_tick_us"]["median"])
    table = format_tick_table(result)
    assert all(f"| {kind} |" in table for kind in TICK_KINDS)


def test_the_timed_systems_compute_what_the_run_computed():
    """The leaf (alone and behind its sources) gives the recorded run's torque on its states:
    the timers time the real work, not a cache hit or a different input."""
    recording = record_law_inputs(load_scenario("diagrams/seed_benchmark.yaml", SHORT), every=20)
    law = recording.controller.law
    expected = [x.evaluate(law).tau for x in recording.inputs]
    timers = make_timers(recording)
    for kind in ("leaf", "leaf_with_sources", "drake_inverse_dynamics",
                 "joint_inverse_dynamics_diagram", "floor", "inverse_dynamics_floor"):
        assert len(timers[kind](lambda: 0)) == len(recording.inputs), kind
    context = recording.controller.CreateDefaultContext()
    from nsimp_drake.experiments.benchmark_ticks import _fix_controller_inputs
    for x, tau in zip(recording.inputs, expected):
        _fix_controller_inputs(recording.controller, context, x)
        np.testing.assert_array_equal(recording.controller.GetOutputPort("tau").Eval(context), tau)


def test_scaling_times_chains_of_every_size_and_fits_an_exponent():
    law, inputs = chain_law_inputs(10, 3)
    assert (law.n, law.r) == (10, 4) and np.all(np.isfinite(inputs[0].evaluate(law).tau))
    result = scaling_benchmark((7, 10), states=5, rounds=1, clock="cpu")
    assert [row["n"] for row in result["scaling"]] == [7, 10]
    slope = np.log(result["scaling"][1]["median_us"] / result["scaling"][0]["median_us"]) / np.log(10 / 7)
    np.testing.assert_allclose(result["scaling_exponent"], slope)


def test_bench_command_writes_json_table_and_plot(tmp_path, capsys):
    from nsimp_drake.cli.main import main

    out = tmp_path / "bench"
    assert main(["bench", "diagrams/seed_benchmark.yaml", "--out", str(out), "--set",
                 "{duration_s: 0.3, metrics_start_s: 0.1, disturbances: []}", "--every", "20",
                 "--rounds", "1", "--realtime-runs", "3"]) == 0
    assert "| law |" in capsys.readouterr().out
    result = json.loads((out / "benchmark.json").read_text())
    assert result["states"] == 16
    for key in ("law_tick_us", "leaf_tick_us", "drake_inverse_dynamics_tick_us"):
        assert set(result[key]) == {"median", "p90", "p99"}
    assert set(result["realtime_factor"]) == {"ours", "joint_inverse_dynamics"}
    for name, runs in result["realtime_factor_runs"].items():  # three runs each, the median
        assert len(runs) == 3 and result["realtime_factor"][name] == sorted(runs)[1]
    assert [row["n"] for row in result["scaling"]] == [7, 10, 14, 20]
    assert {"ratio_law_to_drake", "ratio_leaf_to_drake", "scaling_exponent"} <= set(result)
    assert (out / "benchmark.png").stat().st_size > 0 and (out / "benchmark.md").is_file()


def test_bench_refuses_a_bad_out_before_it_starts(tmp_path, capsys, monkeypatch):
    """`--out` is checked as a run's is: a file, or an earlier benchmark without --overwrite,
    is one line and exit 2, before any timing."""
    from nsimp_drake.cli import bench
    from nsimp_drake.cli.main import main

    monkeypatch.setattr(bench, "run_benchmark", lambda *a: pytest.fail("benchmark started"))
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    earlier = tmp_path / "earlier"
    earlier.mkdir()
    (earlier / "benchmark.json").write_text("{}")
    for out, reason in ((a_file, "an existing file"), (earlier, "give --overwrite")):
        assert main(["bench", "--out", str(out)]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and "--out must be" in lines[0] and reason in lines[0], lines


@pytest.mark.parametrize("option", ["--realtime-runs", "--rounds", "--every"])
def test_bench_refuses_a_count_below_one(tmp_path, capsys, option):
    """A count of 0 is one line naming the option, and exit 2, before any timing or output."""
    from nsimp_drake.cli.main import main

    out = tmp_path / "bench"
    assert main(["bench", "--out", str(out), option, "0"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"{option} must be an integer >= 1, got 0" in lines[0], lines
    assert not out.exists()
