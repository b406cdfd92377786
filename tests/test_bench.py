"""regmpc bench: the smoke grid runs, a second call runs only what is missing, a broken run is
retried once and reported, and the report draws and tabulates what is there."""

import json
import pathlib
import shutil

import gymnasium as gym
import numpy as np
import pytest
import torch

import regmpc
from regmpc import RegularizedMPC
from regmpc.app.cli import main
from regmpc.bench.grid import load_grid
from regmpc.common.evaluation import evaluate

SMOKE = pathlib.Path(__file__).parent.parent / "benchmarks" / "grids" / "smoke.yml"


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    out = tmp_path_factory.mktemp("campaign")
    assert main(["bench", "run", str(SMOKE), "--out", str(out)]) == 0
    return out


def results(out: pathlib.Path) -> dict[str, float]:
    return {str(path.parent.relative_to(out)): path.stat().st_mtime_ns for path in out.glob("*/*/seed*/result.json")}


def test_the_smoke_grid_gives_every_agent_kind_a_complete_result_folder(campaign):
    agents = {"cem_dae", "adam", "pets", "sac", "td3", "ddpg"}
    assert set(results(campaign)) == {f"Pendulum-v1/{agent}/seed0" for agent in agents}
    folder = campaign / "Pendulum-v1" / "cem_dae" / "seed0"
    timing = json.loads((folder / "timing.json").read_text())
    assert timing["planning_s"] > 0 and timing["model_fit_s"] > 0 and timing["env_s"] > 0
    assert abs(sum(value for key, value in timing.items() if key != "total_s") - timing["total_s"]) < 1e-6
    episodes = (folder / "episodes.csv").read_text().splitlines()
    assert episodes[0] == "episode,return,length,planning_s,fit_s" and len(episodes) == 4  # 150 steps of 50-step episodes
    per_episode = [[float(value) for value in row.split(",")] for row in episodes[1:]]
    assert per_episode[0][3:] == [0.0, 0.0] and all(
        row[3] > 0 and row[4] > 0 for row in per_episode[1:]
    )  # random, then planned
    assert sum(row[3] for row in per_episode) == pytest.approx(timing["planning_s"], rel=0.01)
    sac = (campaign / "Pendulum-v1" / "sac" / "seed0" / "episodes.csv").read_text().splitlines()
    assert sac[0] == "episode,return,length"
    settings = json.loads((folder / "settings.json").read_text())
    assert settings["settings"]["planner"] == "cem" and "torch" in settings["versions"]
    machine = settings["machine"]  # what tells timings from two machines apart
    assert machine["cpu_capability"] == torch.backends.cpu.get_cpu_capability() and machine["cpu_model"]
    assert machine["auto_planning_dtype"] in ("float32", "bfloat16") and machine["threads"] >= 1
    assert machine["auto_fit_dtype"] in ("float32", "bfloat16")
    evaluation = json.loads((folder / "evaluation.json").read_text())
    assert len(evaluation["returns"]) == 1
    kept = RegularizedMPC.load(folder / "agent.zip")  # the final agent, evaluated again to the same return
    again = evaluate(kept, gym.make("Pendulum-v1", max_episode_steps=50), 1, seed=evaluation["seed"], progress=False)
    assert again == pytest.approx(evaluation["returns"])
    kept.load_replay_buffer(folder / "replay_buffer.npz")  # and every transition it trained on
    assert kept.replay_buffer.size() == 150
    assert not (campaign / "Pendulum-v1" / "sac" / "seed0" / "agent.zip").exists()  # an SB3 zip would hold pickles


def test_a_second_call_runs_only_what_is_missing(campaign, tmp_path, capsys):
    out = tmp_path / "copy"
    shutil.copytree(campaign, out)
    before = results(out)
    (out / "Pendulum-v1" / "sac" / "seed0" / "result.json").unlink()
    (out / "Pendulum-v1" / "td3" / "seed0" / "timing.json").write_text("{}")  # complete runs are not looked into
    capsys.readouterr()
    assert main(["bench", "run", str(SMOKE), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "6 runs, 5 complete" in printed and "[1/1] Pendulum-v1/sac/seed0" in printed
    after = results(out)
    assert {run for run in after if after[run] != before.get(run)} == {"Pendulum-v1/sac/seed0"}


def test_a_complete_run_whose_settings_changed_since_is_named_and_kept(campaign, tmp_path, capsys):
    out = tmp_path / "copy"
    shutil.copytree(campaign, out)
    before = results(out)
    grid = tmp_path / "edited.yml"
    edited = SMOKE.read_text().replace("max_episode_steps: 50", "max_episode_steps: 40")
    grid.write_text(edited.replace("batch_size: 32, policy", "batch_size: 16, policy"))  # the model-free agents
    capsys.readouterr()
    assert main(["bench", "run", str(grid), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "6 runs, 6 complete" in printed
    assert "Pendulum-v1/sac/seed0 is complete but ran with other settings, env_kwargs than the grid now gives" in printed
    assert "Pendulum-v1/cem_dae/seed0 is complete but ran with other env_kwargs than" in printed
    assert results(out) == before  # nothing rerun, nothing lost


def test_agents_seeds_and_tasks_pick_part_of_a_grid_and_a_name_it_lacks_is_refused(tmp_path, capsys):
    out = tmp_path / "part"
    assert main(["bench", "run", str(SMOKE), "--out", str(out), "--agents", "sac", "td3", "--seeds", "0"]) == 0
    assert set(results(out)) == {"Pendulum-v1/sac/seed0", "Pendulum-v1/td3/seed0"}
    assert "2 runs, 0 complete" in capsys.readouterr().out
    assert main(["bench", "run", str(SMOKE), "--out", str(out), "--agents", "sacc"]) == 2
    assert "The grid has no agent sacc; its agents are adam, cem_dae, ddpg, pets, sac, td3." in capsys.readouterr().err
    assert main(["bench", "run", str(SMOKE), "--out", str(out), "--seeds", "3"]) == 2
    assert "The grid has no seed 3; its seeds are 0." in capsys.readouterr().err
    assert main(["bench", "run", str(SMOKE), "--out", str(out), "--tasks", "Pendulum-v2"]) == 2
    assert "The grid has no task Pendulum-v2; its tasks are Pendulum-v1." in capsys.readouterr().err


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


def test_a_failing_run_is_retried_once_reported_and_listed_as_missing(tmp_path, capsys):
    grid = tmp_path / "grid.yml"
    grid.write_text(
        SMOKE.read_text().replace(
            "  ddpg:\n    algo: ddpg\n", "  broken:\n    algo: regmpc\n    settings: {horizon: 0}\n  ddpg:\n    algo: ddpg\n"
        )
    )
    out = tmp_path / "out"
    assert main(["bench", "run", str(grid), "--out", str(out)]) == 2
    said = capsys.readouterr()
    assert "1 run(s) failed twice: Pendulum-v1/broken/seed0" in said.err
    assert "attempt 1 of 2" in said.out and "attempt 2 of 2" in said.out
    failure = json.loads((out / "failures" / "Pendulum-v1__broken__seed0.json").read_text())
    assert len(failure["errors"]) == 2 and "horizon must be an integer in [1, 1000]" in failure["errors"][1]
    assert len(results(out)) == 6  # the others ran
    assert main(["bench", "report", str(out)]) == 0
    table = (out / "report.md").read_text()
    assert "6 complete runs (6 of the 7 its grids name)" in table and "Missing (1): Pendulum-v1/broken/seed0." in table
    assert "Failed twice in the last run of the campaign: Pendulum-v1/broken/seed0." in table


PENDULUM, SAC = "tasks: {Pendulum-v1: {timesteps: 10}}\n", "agents: {a: {algo: sac}}\n"


@pytest.mark.parametrize(
    "text, message",
    [
        ("seeds: [0]\ntasks: {Pendulum-v1: {timesteps: 10}}\n", "needs a 'agents' entry"),
        ("seeds: [0]\ntasks: {Pendulum-v1: {timesteps: 10}}\nagents: {a: {algo: ppo}}\n", "needs an algo, one of regmpc,"),
        ("seeds: 0\ntasks: {Pendulum-v1: {timesteps: 10}}\nagents: {a: {algo: sac}}\n", "seeds must be a non-empty list"),
        (
            "seeds: [0]\ntasks: {Pendulum-v1: {steps: 10}}\nagents: {a: {algo: sac}}\n",
            "has 'steps'; it accepts env_kwargs, timesteps",
        ),
        (
            "seeds: [0]\ntasks: {Pendulum-v1: {}}\nagents: {a: {algo: sac}}\n",
            "timesteps of a on Pendulum-v1 must be a positive",
        ),
        ("seeds: [0]\nepisodes: 3\ntasks: {}\nagents: {}\n", "has 'episodes'; it accepts agents, eval_episodes, seeds, tasks"),
        (
            "seeds: [0]\ntasks: {Pendulum-v1: {timesteps: 10}}\nagents: {a: {algo: regmpc, shipped_config: no_thanks}}\n",
            "shipped_config of a must be true or false, got 'no_thanks'",
        ),
    ],
)
def test_a_bad_grid_is_refused_with_what_it_accepts(tmp_path, text, message):
    grid = tmp_path / "grid.yml"
    grid.write_text(text)
    with pytest.raises(ValueError, match=message):
        load_grid(grid)


def test_grids_run_seed_by_seed_with_the_shipped_settings():
    runs = load_grid(SMOKE.parent / "halfcheetah.yml")
    assert [run.seed for run in runs] == sorted(run.seed for run in runs)
    first = runs[0]
    assert first.run_id == "HalfCheetah-v5/cem_dae/seed0" and first.timesteps == 10_000
    assert first.settings["planner_kwargs"] == {"population_size": 200, "n_elites": 20, "iterations": 5}
    assert "n_timesteps" not in first.settings and "policy" not in first.settings


def test_an_agent_without_the_shipped_config_keeps_only_its_own_settings(tmp_path):
    grid = tmp_path / "grid.yml"
    grid.write_text(
        "seeds: [0]\ntasks: {HalfCheetah-v5: {timesteps: 10}}\nagents:\n"
        "  shipped: {algo: regmpc_adam, settings: {horizon: 15}}\n"
        "  pinned: {algo: regmpc_adam, shipped_config: false, settings: {horizon: 15}}\n"
    )
    shipped, pinned = load_grid(grid)
    assert shipped.settings["horizon"] == pinned.settings["horizon"] == 15
    assert shipped.settings["reg_weight"] == 1.0 and pinned.settings == {"horizon": 15}


@pytest.mark.slow  # starting a local Ray takes about a minute here; needs the bench extra (pip install -e ".[bench]")
def test_on_ray_each_run_is_a_task_and_the_results_are_the_same_files(tmp_path, capsys):
    grid = tmp_path / "grid.yml"
    grid.write_text(
        SMOKE.read_text().split("  cem_dae:")[0]
        + "  sac:\n    algo: sac\n    settings: {learning_starts: 50}\n  td3:\n    algo: td3\n"
    )
    out = tmp_path / "out"
    assert main(["bench", "run", str(grid), "--out", str(out), "--workers", "2"]) == 0
    assert set(results(out)) == {"Pendulum-v1/sac/seed0", "Pendulum-v1/td3/seed0"}
    assert "[2/2]" in capsys.readouterr().out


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
