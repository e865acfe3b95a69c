"""The tick benchmark runs and reports what it says (its figures are printed, never asserted)."""

import json

import numpy as np

from nsimp_drake.experiments.benchmark import (
    TICK_KINDS,
    format_tick_table,
    main,
    record_law_inputs,
    tick_benchmark,
)
from nsimp_drake.experiments.scenario import load_scenario


def test_records_one_input_per_tick_and_times_every_kind():
    # No disturbance: the seed's pulse at 6 s is after the end, which is refused, not dropped.
    scenario = load_scenario("diagrams/seed_benchmark.yaml",
                             "{duration_s: 0.6, metrics_start_s: 0.1, disturbances: []}")
    inputs, controller = record_law_inputs(scenario, every=10)
    assert len(inputs) == 61  # ticks at 0, 1 ms, ..., 600 ms, every 10th kept
    np.testing.assert_allclose([x.t for x in inputs[:3]], [0.0, 0.01, 0.02])
    result = tick_benchmark(inputs, controller, rounds=1, clock="cpu")
    for kind in TICK_KINDS:
        figures = result[f"{kind}_tick_us"]
        assert 0.0 < figures["median"] <= figures["p90"] <= figures["p99"], kind
    assert result["ratio_law_to_drake"] == (result["law_tick_us"]["median"]
                                            / result["drake_inverse_dynamics_tick_us"]["median"])
    table = format_tick_table(result)
    assert all(f"| {kind} |" in table for kind in TICK_KINDS)


def test_command_line_writes_json(tmp_path, capsys):
    out = tmp_path / "ticks.json"
    assert main(["diagrams/seed_benchmark.yaml", "--set",
                 "{duration_s: 0.3, metrics_start_s: 0.1, disturbances: []}",
                 "--every", "20", "--rounds", "1", "--json", str(out)]) == 0
    assert "| law |" in capsys.readouterr().out
    assert json.loads(out.read_text())["states"] == 16
