"""regmpc bench run: the smoke grid runs, a second call runs only what is missing, a broken run is
retried once and reported, and a grid picks its agents' shipped settings (the report: test_bench_report.py)."""

import json
import shutil

import gymnasium as gym
import pytest
import torch

from regmpc import RegularizedMPC
from regmpc.app.cli import main
from regmpc.bench.grid import load_grid
from regmpc.common.evaluation import evaluate
from tests.helpers import SMOKE
from tests.helpers import bench_results as results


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
