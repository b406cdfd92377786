"""The reactor experiment end to end on a tiny budget (the real run is recorded in benchmarks/LOG.md)."""

import json

import numpy as np
import pytest

from regmpc.app.cli import main
from regmpc.experiments.reactor import VARIANTS, ReactorExperimentConfig, run_reactor_experiment, settling_hours


def test_settling_time():
    product = np.array([100.0, 120.0, 129.5, 131.5, 129.8, 130.2, 130.1])
    assert settling_hours(product) == 0.1 * 4  # within 1 of 130 from index 4 on
    assert settling_hours(np.full(5, 130.0)) == 0.0
    assert settling_hours(np.array([130.0, 100.0])) == float("inf")


def test_reactor_command_writes_figure_table_and_results(tmp_path, capsys):
    output = tmp_path / "reactor"
    arguments = [
        "reactor",
        "--plants",
        "20",
        "--iterations",
        "5",
        "--lstm-epochs",
        "2",
        "--dae-epochs",
        "1",
        "--output",
        str(output),
        "--no-progress",
    ]
    assert main(arguments) == 0
    results = json.loads((output / "reactor_results.json").read_text())
    assert set(results["table"]) == set(VARIANTS)
    assert results["config"]["objective"] == "euclidean"  # the paper's distance, by default
    pi = results["table"]["PI strategy"]
    assert pi["hours_to_F4_within_1"] > 10 and not pi["crossed_3000_kPa"]  # the PI strategy is slow but safe
    table = (output / "reactor_table.md").read_text()
    assert all(name in table for name in VARIANTS)
    png = (output / "reactor_figure1.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
    assert "4/4 executing on the real plant" in capsys.readouterr().out


def test_unknown_objective_is_rejected_before_any_work(tmp_path):
    with pytest.raises(ValueError, match="euclidean, squared"):
        run_reactor_experiment(ReactorExperimentConfig(objective="manhattan"), tmp_path / "never")
    assert not (tmp_path / "never").exists()


@pytest.mark.slow
def test_the_papers_figure_1_claim_holds_at_the_default_settings(tmp_path):
    # The full experiment (about 25 minutes on 2 cores): the paper's data, objective and penalty.
    results = run_reactor_experiment(ReactorExperimentConfig(), tmp_path / "reactor", progress=False)
    pi, free, dae = (results["table"][name] for name in VARIANTS)
    assert dae["hours_to_F4_within_1"] < 0.5 * pi["hours_to_F4_within_1"]
    assert not dae["crossed_3000_kPa"]
    assert free["crossed_3000_kPa"] or free["hours_to_F4_within_1"] == float("inf")
    assert dae["rms_gap_F4"] < 0.5 * free["rms_gap_F4"] and dae["rms_gap_P"] < 0.5 * free["rms_gap_P"]
