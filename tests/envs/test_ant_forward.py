"""regmpc/AntGear30Forward-v5 pays the paper's Ant objective and reports what Ant-v5 would have paid;
a benchmark run's episodes.csv shows the forward velocity and that Ant-v5 return."""

import gymnasium as gym
import numpy as np
import pytest

import regmpc  # noqa: F401  (registers the project's environments)
from regmpc.bench.episode_env import EpisodeStats, write_episodes_csv


def test_the_forward_ant_pays_velocity_less_control_and_keeps_ant_v5s_reward_and_ending():
    forward, standard = gym.make("regmpc/AntGear30Forward-v5"), gym.make("regmpc/AntGear30-v5")
    forward.reset(seed=3), standard.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(200):
        action = rng.uniform(-1, 1, 8)
        obs_f, reward_f, done_f, _, info_f = forward.step(action)
        obs_s, reward_s, done_s, _, info_s = standard.step(action)
        np.testing.assert_array_equal(obs_f, obs_s)
        assert reward_f == pytest.approx(info_s["x_velocity"] - 0.5 * float(np.sum(action**2)))
        assert info_f["ant_v5_reward"] == reward_s and done_f == done_s
        if done_s:
            break


def test_episode_stats_give_one_number_per_episode_and_reach_episodes_csv(tmp_path):
    env = EpisodeStats(gym.make("regmpc/AntGear30Forward-v5", max_episode_steps=20))
    velocities, paid = [], []
    for episode in range(2):
        env.reset(seed=episode)
        steps = []
        while True:
            _, _, terminated, truncated, info = env.step(env.action_space.sample())
            steps.append(info)
            if terminated or truncated:
                break
        velocities.append(np.mean([info["x_velocity"] for info in steps]))
        paid.append(np.sum([info["ant_v5_reward"] for info in steps]))
    columns = env.columns({}, 2)
    assert columns["forward_velocity"] == pytest.approx(velocities) and columns["ant_v5_return"] == pytest.approx(paid)
    resumed = env.columns({"forward_velocity": [0.5], "ant_v5_return": [3.0]}, 3)  # after a checkpoint's episode
    assert resumed["forward_velocity"] == pytest.approx([0.5, *velocities]) and len(resumed["ant_v5_return"]) == 3
    assert env.columns({}, 3) == {}  # a column a resumed run's earlier episodes lack is dropped, not misaligned
    write_episodes_csv(tmp_path / "episodes.csv", [1.0, 2.0], [20, 20], columns)
    lines = (tmp_path / "episodes.csv").read_text().splitlines()
    assert lines[0] == "episode,return,length,forward_velocity,ant_v5_return" and len(lines) == 3
    assert float(lines[2].split(",")[3]) == pytest.approx(velocities[1], rel=1e-5)


def test_an_env_without_those_infos_has_no_extra_columns():
    env = EpisodeStats(gym.make("Pendulum-v1", max_episode_steps=5))
    env.reset(seed=0)
    for _ in range(5):
        env.step(env.action_space.sample())
    assert env.finished == 1 and env.columns({}, 1) == {}


def test_the_report_tabulates_the_forward_velocity_of_runs_that_recorded_it(tmp_path):
    from regmpc.bench.report import episode_column, velocity_table

    write_episodes_csv(tmp_path / "episodes.csv", [0.0] * 10, [1000] * 10, {"forward_velocity": [0.1 * i for i in range(10)]})
    velocity = episode_column(tmp_path / "episodes.csv", "forward_velocity")
    assert velocity == pytest.approx([0.1 * i for i in range(10)])
    assert episode_column(tmp_path / "episodes.csv", "ant_v5_return") is None
    groups = {("regmpc/AntGear30-v5", "cem_dae"): [{"forward_velocity": velocity}], ("Pendulum-v1", "cem"): [{}]}
    lines = velocity_table(groups)
    assert lines[-1] == "| regmpc/AntGear30-v5 | cem_dae | 1 | 0.80 |"  # episodes 8-10: 0.7, 0.8, 0.9
    assert velocity_table({("Pendulum-v1", "cem"): [{"forward_velocity": None}]}) == []


def test_the_velocity_table_of_long_runs_has_their_later_windows():
    from regmpc.bench.report import velocity_table

    fifty = [0.01 * episode for episode in range(1, 51)]  # episode k at k/100 m/s
    groups = {
        ("regmpc/AntGear30-v5", "sac"): [{"forward_velocity": fifty}],
        ("regmpc/AntGear30-v5", "cem"): [{"forward_velocity": fifty[:30]}],
    }
    lines = velocity_table(groups)
    assert "| task | agent | seeds | eps 8-10 | eps 21-25 | eps 46-50 |" in lines
    assert "| regmpc/AntGear30-v5 | sac | 1 | 0.09 | 0.23 | 0.48 |" in lines
    assert "| regmpc/AntGear30-v5 | cem | 1 | 0.09 | 0.23 | - |" in lines  # 30 episodes: 46-50 not reached
