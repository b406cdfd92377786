"""regmpc bench report: it tabulates and draws what is there, keeps runs of changed settings apart,
pools what is one configuration, and names what is missing."""

import json
import pathlib
import shutil

import numpy as np
import pytest

import regmpc
from regmpc.app.cli import main
from tests.helpers import SMOKE


def test_the_report_tabulates_and_draws_every_complete_run(campaign, capsys):
    assert main(["bench", "report", str(campaign)]) == 0
    table = (campaign / "report.md").read_text()
    assert "6 complete runs (6 of the 6 its grids name)" in table
    assert sum(line.startswith("| Pendulum-v1 |") for line in table.splitlines()) == 6
    assert (campaign / "curves.png").stat().st_size > 10_000
    assert "Missing" not in table and "replayed draws" not in table


def test_the_report_marks_finals_evaluated_with_replayed_draws(campaign, tmp_path):
    out = tmp_path / "copy"
    shutil.copytree(campaign, out)
    for agent in ("cem_dae", "sac", "pets"):  # as 0.5.0 wrote them: evaluation.json without its version
        folder = out / "Pendulum-v1" / agent / "seed0"
        evaluation = json.loads((folder / "evaluation.json").read_text())
        assert evaluation.pop("regmpc") == regmpc.__version__
        (folder / "evaluation.json").write_text(json.dumps(evaluation))
        settings = json.loads((folder / "settings.json").read_text())
        settings["versions"]["regmpc"] = "0.5.0"
        (folder / "settings.json").write_text(json.dumps(settings))
    resumed = out / "Pendulum-v1" / "pets" / "seed0" / "result.json"  # started under 0.5.0, finished under this version
    outcome = json.loads(resumed.read_text())
    outcome["resumed"] = [{"episodes": 1, "versions": {"regmpc": regmpc.__version__}}]
    resumed.write_text(json.dumps(outcome))
    assert main(["bench", "report", str(out)]) == 0
    table = (out / "report.md").read_text()
    rows = {line.split(" | ")[1]: line for line in table.splitlines() if line.startswith("| Pendulum")}
    assert "(replayed draws: 1 of 1)" in rows["cem_dae"]
    assert "replayed" not in rows["sac"] + rows["adam"]  # SAC's deterministic actions draw nothing; adam ran as now
    assert "replayed" not in rows["pets"]
    assert "'replayed draws': finals evaluated by regmpc 0.5.0 or earlier" in table


def test_the_report_keeps_runs_of_settings_since_changed_apart(campaign, tmp_path):
    out = tmp_path / "copy"
    shutil.copytree(campaign, out)
    (out / "grid.yml").write_text(SMOKE.read_text().replace("batch_size: 32, policy", "batch_size: 16, policy"))
    assert main(["bench", "report", str(out)]) == 0
    table = (out / "report.md").read_text()
    assert "| Pendulum-v1 | sac (earlier settings) | 1 |" in table and "| Pendulum-v1 | cem_dae | 1 |" in table
    assert "Missing (3): Pendulum-v1/sac/seed0, Pendulum-v1/td3/seed0, Pendulum-v1/ddpg/seed0." in table
    assert "settings the grid no longer gives (3;" in table


def test_a_report_of_named_agents_lists_the_new_config_missing_and_the_earlier_rows_runs(campaign, tmp_path):
    out = tmp_path / "copy"
    shutil.copytree(campaign, out)
    (out / "grid.yml").write_text(SMOKE.read_text().replace("batch_size: 32, policy", "batch_size: 16, policy"))
    claim = tmp_path / "claim"
    assert main(["bench", "report", str(out), "--agents", "sac", "sac (earlier settings)", "-o", str(claim)]) == 0
    table = (claim / "report.md").read_text()
    assert "| Pendulum-v1 | sac (earlier settings) | 1 |" in table and "| Pendulum-v1 | sac |" not in table
    assert "Missing (1): Pendulum-v1/sac/seed0." in table  # the grid's sac, not run under its settings yet
    assert "settings the grid no longer gives (1; rows marked 'earlier settings', delete their folders to rerun): " in table


def report_under_changed_grid(campaign: pathlib.Path, tmp_path: pathlib.Path, old: str, new: str) -> str:
    """The report of a copy of the smoke campaign whose grid has ``old`` replaced by ``new``."""
    out = tmp_path / "copy"
    shutil.copytree(campaign, out)
    grid = SMOKE.read_text().replace(old, new)
    assert new in grid
    (out / "grid.yml").write_text(grid)
    assert main(["bench", "report", str(out)]) == 0
    return (out / "report.md").read_text()


def test_a_speed_setting_added_since_keeps_the_runs_one_configuration(campaign, tmp_path):
    table = report_under_changed_grid(campaign, tmp_path, "n_restarts: 2}}", "n_restarts: 2}, planning_compile: true}")
    assert "| Pendulum-v1 | adam | 1 |" in table and "earlier settings" not in table


def test_settings_a_run_never_reads_keep_it_one_configuration(campaign, tmp_path):
    # adam plans without a regulariser, so a penalty weight is never read, and algo regmpc_adam plans with Adam anyway
    table = report_under_changed_grid(
        campaign, tmp_path, "regularizer: none,", "regularizer: none, reg_weight: 3.0, planner: adam,"
    )
    assert "| Pendulum-v1 | adam | 1 |" in table and "earlier settings" not in table


def test_a_planner_written_out_as_its_algorithms_own_keeps_the_runs_one_configuration(campaign, tmp_path):
    # without the shipped entry (which names planner: cem) the grid's settings leave the planner to algo regmpc
    shipped_off = "    algo: regmpc\n    shipped_config: false\n"
    table = report_under_changed_grid(campaign, tmp_path, "    algo: regmpc\n", shipped_off)
    assert "| Pendulum-v1 | cem_dae | 1 |" in table and "earlier settings" not in table


def test_a_penalty_weight_changed_under_a_regulariser_is_another_configuration(campaign, tmp_path):
    table = report_under_changed_grid(campaign, tmp_path, "      horizon: 5\n", "      horizon: 5\n      reg_weight: 3.0\n")
    assert "| Pendulum-v1 | cem_dae (earlier settings) | 1 |" in table
    # adam's regularizer: none and PETS's default (no regulariser) never read the weight
    assert "| Pendulum-v1 | adam | 1 |" in table and "| Pendulum-v1 | pets | 1 |" in table


def test_runs_of_two_configs_both_replaced_since_are_not_pooled(campaign, tmp_path):
    older, newer = tmp_path / "older", tmp_path / "newer"
    for folder in (older, newer):
        shutil.copytree(campaign, folder)
        (folder / "grid.yml").write_text(SMOKE.read_text().replace("batch_size: 32, policy", "batch_size: 16, policy"))
    record = older / "Pendulum-v1" / "sac" / "seed0" / "settings.json"  # as if it ran under a third config
    record.write_text(record.read_text().replace('"batch_size": 32', '"batch_size": 8'))
    assert main(["bench", "report", str(older), str(newer), "-o", str(tmp_path / "both")]) == 0
    table = (tmp_path / "both" / "report.md").read_text()
    assert "| Pendulum-v1 | sac (earlier settings) | 1 |" in table
    assert "| Pendulum-v1 | sac (earlier settings 2) | 1 |" in table
    assert "| Pendulum-v1 | td3 (earlier settings) | 2 |" in table  # one config in both folders: its seeds pooled
    assert "Missing (3): Pendulum-v1/sac/seed0, Pendulum-v1/td3/seed0, Pendulum-v1/ddpg/seed0." in table


def test_two_folders_of_one_grid_name_a_missing_run_once(campaign, tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    for folder in (first, second):
        shutil.copytree(campaign, folder)
    shutil.rmtree(first / "Pendulum-v1" / "sac")
    shutil.rmtree(second / "Pendulum-v1")
    assert main(["bench", "report", str(first), str(second), "-o", str(tmp_path / "both")]) == 0
    table = (tmp_path / "both" / "report.md").read_text()
    assert "5 complete runs (5 of the 6 its grids name)" in table and "Missing (1): Pendulum-v1/sac/seed0." in table


def test_a_missing_run_is_counted_from_a_run_of_the_same_settings_under_another_name(campaign, tmp_path):
    grid_folder, ablation = tmp_path / "grid", tmp_path / "ablation"
    shutil.copytree(campaign, grid_folder)
    shutil.rmtree(grid_folder / "Pendulum-v1" / "td3")  # sac ran td3's settings too, but as another algorithm
    shutil.copytree(campaign / "Pendulum-v1" / "td3", ablation / "Pendulum-v1" / "td3_again")
    record = ablation / "Pendulum-v1" / "td3_again" / "seed0" / "settings.json"
    record.write_text(record.read_text().replace('"agent": "td3"', '"agent": "td3_again"'))
    assert main(["bench", "report", str(grid_folder), str(ablation), "-o", str(tmp_path / "both")]) == 0
    table = (tmp_path / "both" / "report.md").read_text()
    assert "7 complete runs (6 of the 6 its grids name)" in table and "Missing" not in table
    assert "| Pendulum-v1 | td3 | 1 |" in table and "| Pendulum-v1 | td3_again | 1 |" in table
    assert f"(1): Pendulum-v1/td3/seed0 = {ablation}/Pendulum-v1/td3_again/seed0." in table


def test_the_report_without_rliable_names_the_extra(tmp_path, monkeypatch):
    import importlib.util

    from regmpc.bench.report import report

    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "rliable" else find_spec(name, *a))
    with pytest.raises(
        ValueError, match=r"regmpc bench report needs rliable, which is not installed: pip install 'regmpc\[zoo\]'"
    ):
        report([tmp_path])


def test_a_report_of_named_agents_draws_and_tabulates_only_them(campaign, tmp_path, capsys):
    out = tmp_path / "claim"
    assert main(["bench", "report", str(campaign), "--agents", "cem_dae", "sac", "-o", str(out)]) == 0
    rows = [line for line in (out / "report.md").read_text().splitlines() if line.startswith("| Pendulum-v1")]
    assert [row.split("|")[2].strip() for row in rows] == ["cem_dae", "sac"]
    assert "2 complete runs (2 of the 2 its grids name)" in (out / "report.md").read_text()
    assert main(["bench", "report", str(campaign), "--agents", "nobody", "-o", str(out)]) == 2
    assert "No runs of nobody" in capsys.readouterr().err
    assert main(["bench", "report", str(campaign), "--tasks", "Ant-v5", "-o", str(out)]) == 2
    assert "No runs of Ant-v5" in capsys.readouterr().err


def test_a_report_regenerated_from_the_same_runs_prints_the_same_intervals():
    import numpy as np

    from regmpc.bench.intervals import curve_band, interval

    scores = np.array([3519.0, 5098.0, 3637.0])
    assert interval(scores) == interval(scores)
    returns = np.array([[1.0, 2.0, 3.0], [2.0, 5.0, 1.0], [0.0, 1.0, 4.0]])
    np.testing.assert_array_equal(curve_band(returns)[1], curve_band(returns)[1])


def test_a_curve_window_draws_the_mean_of_the_last_episodes_each_episode_reached():
    import numpy as np

    from regmpc.bench.intervals import trailing_mean

    returns = np.array([[1.0, 2.0, 3.0, 4.0, 5.0], [10.0, 0.0, 10.0, 0.0, 10.0]])
    np.testing.assert_allclose(trailing_mean(returns, 2), [[1.0, 1.5, 2.5, 3.5, 4.5], [10.0, 5.0, 5.0, 5.0, 5.0]])
    np.testing.assert_allclose(trailing_mean(returns, 20), np.cumsum(returns, 1) / np.arange(1, 6))  # longer than the runs
    np.testing.assert_array_equal(trailing_mean(returns, 1), returns)
    with pytest.raises(ValueError, match="at least 1; got 0"):
        trailing_mean(returns, 0)


def test_the_report_draws_windowed_curves_and_refuses_a_window_below_one(campaign, tmp_path, capsys):
    out = tmp_path / "fig6"
    assert main(["bench", "report", str(campaign), "--curve-window", "2", "-o", str(out)]) == 0
    assert (out / "curves.png").stat().st_size > 10_000
    assert main(["bench", "report", str(campaign), "--curve-window", "0", "-o", str(out)]) == 2
    assert "--curve-window is a number of episodes, at least 1; got 0." in capsys.readouterr().err


def test_the_report_tabulates_the_later_episodes_of_long_runs():
    from regmpc.bench.report import later_table

    episodes = [float(number) for number in range(1, 51)]  # episode k returns k
    groups = {
        ("Task-v0", "long"): [{"train": episodes}],
        ("Task-v0", "thirty"): [{"train": episodes[:30]}, {"train": episodes[:32]}],
        ("Task-v0", "short"): [{"train": episodes[:10]}],
    }
    lines = later_table(groups)
    assert "| task | agent | seeds | episodes | last 20 | eps 21-25 | eps 46-50 |" in lines
    assert "| Task-v0 | long | 1 | 50 | 40 | 23 | 48 |" in lines  # 31-50: 40.5, shown as the report rounds
    assert "| Task-v0 | thirty | 2 | 30 | 20 [20, 20] | 23 [23, 23] | - |" in lines  # the last 20 both reached: 11-30
    assert not any("short" in line for line in lines)
    assert later_table({("Task-v0", "short"): groups[("Task-v0", "short")]}) == []


def test_report_intervals_do_not_depend_on_what_ran_before():
    from regmpc.bench.intervals import curve_band, interval

    scores, returns = np.array([19.2, 60.1, 0.3]), np.arange(12.0).reshape(3, 4) ** 1.5
    results = []
    for seed in (1, 2):
        np.random.seed(seed)
        before = np.random.get_state()[1].copy()
        results.append((interval(scores), [band.tolist() for band in curve_band(returns)]))
        assert (np.random.get_state()[1] == before).all()  # the global stream is given back as it was
    assert results[0] == results[1]


def test_the_reports_iqm_and_curve_means_are_rliables_to_the_last_bit():
    from rliable import metrics

    from regmpc.bench.intervals import episode_means, interquartile_mean

    generator = np.random.default_rng(0)
    for runs in range(1, 12):
        scores = generator.normal(1000.0, 900.0, size=(runs, 1))
        assert interquartile_mean(scores) == metrics.aggregate_iqm(scores), runs
    assert interquartile_mean(np.array([[3], [1], [2], [9]])) == 2.5  # integers trimmed as floats
    samples = generator.normal(size=(5, 1, 30))  # (runs, tasks, episodes): a bootstrap sample of a curve band
    per_episode = [metrics.aggregate_mean(samples[:, :, episode]) for episode in range(30)]
    np.testing.assert_array_equal(episode_means(samples), per_episode)
