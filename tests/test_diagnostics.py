"""Per-episode diagnostics of a short run, and the command that draws them."""

import math

import gymnasium as gym
import numpy as np
import torch

from regmpc import RegularizedMPC
from regmpc.app.cli import main
from regmpc.regmpc.diagnostics import episode_diagnostics
from tests.helpers import small_planner, tiny_networks

SHORT = dict(horizon=5, model_epochs=3, batch_size=32, learning_starts=50, **tiny_networks([16]))


def short_run(env_id: str = "Pendulum-v1", **settings) -> RegularizedMPC:
    env = gym.make(env_id, max_episode_steps=50)
    agent = RegularizedMPC(env, planner_kwargs=small_planner("cem"), **{**SHORT, **settings}, seed=0)
    agent.learn(200)
    return agent


def test_every_planned_episode_says_how_the_model_reward_and_penalty_did(tmp_path, capsys):
    agent = short_run()
    first, *planned = agent.episode_history
    assert len(planned) == 3
    assert "model_error_1" not in first  # the random episode had no model
    for row in planned:
        for key in ("model_error_1", "model_error_5", "model_error_10", "model_error_30", "penalty_executed", "planning_gain"):
            assert math.isfinite(row[key]) and (key == "planning_gain" or row[key] >= 0), (key, row)
        assert row["reward_error"] < 1e-3  # Pendulum's registered reward is exact
        low, high = np.array(row["observed_min_per_obs"]), np.array(row["observed_max_per_obs"])
        assert low.shape == (3,) and (low <= high).all() and (np.abs(high[:2]) <= 1.0 + 1e-6).all()  # cos, sin
        for k in (1, 5, 10, 30):
            per_obs = row[f"model_error_{k}_per_obs"]
            assert len(per_obs) == 3 and np.isclose(np.mean(per_obs), row[f"model_error_{k}"], rtol=1e-5)
    path = tmp_path / "agent.zip"
    agent.save(path)
    assert main(["plot", "diagnostics", str(path), "-o", str(tmp_path / "diagnostics.png")]) == 0
    assert (tmp_path / "diagnostics.png").stat().st_size > 20_000
    assert "wrote" in capsys.readouterr().out


def test_a_learned_reward_is_diagnosed_by_the_model_and_errors_follow_the_horizon():
    agent = short_run(reward_fn=None)
    policy = agent.policy
    episode = agent.replay_buffer.latest_episode()
    assert episode["observations"].shape == (50, 3) and episode["rewards"].shape == (50,)
    result = episode_diagnostics(policy, episode)
    assert math.isfinite(result["reward_error"]) and result["reward_error"] > 0
    # One step from the real state is the model's own prediction, step by step.
    predicted, _ = policy.dynamics.planning_step(None, 1, "expectation").begin(1)(episode["observations"], episode["actions"])
    spread = torch.cat([episode["observations"], episode["next_observations"][-1:]]).var(0)
    expected = float((((predicted - episode["next_observations"]) ** 2) / spread).mean())
    assert np.isclose(result["model_error_1"], expected, rtol=1e-5)
    per_obs = (((predicted - episode["next_observations"]) ** 2) / spread).mean(0)
    assert np.allclose(result["model_error_1_per_obs"], per_obs.tolist(), rtol=1e-5)


def test_the_diagnostics_command_refuses_a_folder_without_history(tmp_path, capsys):
    assert main(["plot", "diagnostics", str(tmp_path)]) == 2
    assert "has no episode_history.json" in capsys.readouterr().err


def test_observation_groups_come_from_gymnasiums_observation_structure():
    from stable_baselines3.common.vec_env import DummyVecEnv

    from regmpc.regmpc.diagnostics import observation_groups

    def groups(env_id, wrapper=None, **kwargs):
        return observation_groups(DummyVecEnv([lambda: (wrapper or (lambda e: e))(gym.make(env_id, **kwargs))]))

    assert groups("regmpc/AntGear30-v5") == {"qpos": (0, 13), "qvel": (13, 27), "cfrc_ext": (27, 105)}
    assert groups("regmpc/AntGear30-v5", include_cfrc_ext_in_observation=False) == {"qpos": (0, 13), "qvel": (13, 27)}
    assert groups("regmpc/HalfCheetahDisplacement-v5") == {"qpos": (0, 8), "qvel": (8, 17), "rest": (17, 18)}
    assert groups("Pendulum-v1") == {}  # it does not describe its observation
    assert groups("HalfCheetah-v5", wrapper=lambda e: gym.wrappers.FrameStackObservation(e, 2)) == {}


def test_group_errors_are_the_means_of_their_observations_and_are_drawn(tmp_path):
    import matplotlib.pyplot as plt

    from regmpc.app.diagnostics_plot import _group_panel, plot_diagnostics

    agent = short_run()
    result = episode_diagnostics(agent.policy, agent.replay_buffer.latest_episode(), {"angle": (0, 2), "speed": (2, 3)})
    for k in (1, 30):
        per_obs = result[f"model_error_{k}_per_obs"]
        assert np.isclose(result[f"model_error_{k}_angle"], np.mean(per_obs[:2]), rtol=1e-6)
        assert np.isclose(result[f"model_error_{k}_speed"], per_obs[2], rtol=1e-6)
    history = [{**row, **result} if "model_error_1" in row else row for row in agent.episode_history]
    assert plot_diagnostics(history, tmp_path / "d.png", "groups").stat().st_size > 20_000
    figure, axis = plt.subplots()
    _group_panel(axis, history, np.array([row["episode"] for row in history]))
    assert sorted(line.get_label() for line in axis.lines) == [
        "angle, 1 step(s)",
        "angle, 30 step(s)",
        "speed, 1 step(s)",
        "speed, 30 step(s)",
    ]
    plt.close(figure)


def test_a_mujoco_run_records_each_observation_groups_error():
    agent = short_run("HalfCheetah-v5")
    planned = [row for row in agent.episode_history if "model_error_1" in row]
    assert planned
    for row in planned:
        per_obs = row["model_error_30_per_obs"]
        assert np.isclose(row["model_error_30_qpos"], np.mean(per_obs[:8]), rtol=1e-6)
        assert np.isclose(row["model_error_30_qvel"], np.mean(per_obs[8:]), rtol=1e-6)


def test_the_diagnostics_figure_ticks_whole_episodes_and_plain_numbers(tmp_path, monkeypatch):
    import json
    import pathlib

    import regmpc.app.diagnostics_plot as diagnostics_plot

    drawn = {}
    monkeypatch.setattr(diagnostics_plot, "save_figure", lambda figure, path: drawn.setdefault("figure", figure))
    folder = pathlib.Path(__file__).parent.parent / "benchmarks/results/halfcheetah/HalfCheetah-v5/adam_dae/seed0"
    history = json.loads((folder / "episode_history.json").read_text())[:3]  # three episodes: ticks 1.5 apart before
    diagnostics_plot.plot_diagnostics(history, tmp_path / "d.png", "three")
    figure = drawn["figure"]
    figure.canvas.draw()
    for axis in figure.axes[:8]:
        assert all(float(tick).is_integer() for tick in axis.get_xticks()), axis.get_title()
    (planner,) = [axis for axis in figure.axes if axis.get_title().startswith("planner")]
    labels = [label.get_text() for label in planner.get_yticklabels()]
    assert labels and not any("^" in label for label in labels), labels  # 1, 3, -1, not $-10^{0}$
