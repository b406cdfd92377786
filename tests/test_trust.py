"""Bad input and bad luck, as a user and an attacker meet them: each case once failed (issue 13)."""

import json
import logging
import zipfile

import gymnasium as gym
import numpy as np
import pytest
import torch
from regmpc_envs.two_phase_reactor import SHUTDOWN_PRESSURE, TwoPhaseReactorEnv
from stable_baselines3.common.monitor import Monitor

from regmpc import RegularizedMPC
from regmpc.app.cli import main
from regmpc.planning import MPPIPlanner, TrajectoryObjective
from regmpc.planning.mppi import mppi_weights
from tests.helpers import TINY_AGENT, short_pendulum, small_planner, tiny_networks


# ----------------------------------------------------------------------------- 2: one NaN in training
class OneNaNObservation(gym.Wrapper):
    """Sets obs[0] to NaN once, at step ``at`` of the wrapper's life (a glitching sensor)."""

    def __init__(self, env: gym.Env, at: int = 57) -> None:
        super().__init__(env)
        self.at, self.steps = at, 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        if self.steps == self.at:
            obs = obs.copy()
            obs[0] = np.nan
        return obs, reward, terminated, truncated, info


def test_a_nan_observation_in_training_is_dropped_and_the_agent_still_learns():
    env = Monitor(OneNaNObservation(gym.make("Pendulum-v1")))
    settings = dict(
        TINY_AGENT,
        horizon=15,
        planner_kwargs=dict(population_size=150, n_elites=15),
        model_epochs=50,
        **tiny_networks([64, 64]),
    )
    agent = RegularizedMPC(env, **settings, seed=0)
    with pytest.warns(UserWarning, match=r"2 of 200 transitions with non-finite values \(the first at stored step 56\)"):
        agent.learn(600)
    assert all(np.isfinite(value) for value in agent.last_fit_metrics.values())
    assert all(torch.isfinite(p).all() for p in agent.policy.parameters())
    later = [row["ep_return"] for row in agent.episode_history[1:]]
    assert max(later) > -700  # random actions score about -1200; the NaN version played action 0 forever


# ----------------------------------------------------------------------------- 4: overflow and NaN plans
def test_mppi_with_huge_finite_returns_plans_finite_actions():
    returns = torch.tensor([[1e38, 3e38, -3e38, float("nan")]])
    weights = mppi_weights(returns, temperature=0.01)
    assert torch.isfinite(weights).all() and weights.sum() == pytest.approx(1.0) and weights[0, 1] == 1.0

    class Huge:
        def begin(self, n):
            return lambda obs, action: (obs + action, None)

    objective = TrajectoryObjective(torch.zeros(1, 1), Huge(), lambda o, a, n: 3e38 * n[:, 0])
    plan, info = MPPIPlanner(population_size=64, iterations=3, temperature=1e-3).plan(
        objective, torch.zeros(1, 5, 1), -torch.ones(1), torch.ones(1)
    )
    assert torch.isfinite(plan).all() and not info["failed"].any()


def test_a_nan_state_is_a_failed_plan_not_a_nan_action(caplog):
    agent = RegularizedMPC("Pendulum-v1", **TINY_AGENT, seed=0)
    obs = np.zeros((2, 3), dtype=np.float32)
    _, state = agent.predict(obs)
    poisoned = (state[0].copy(),)
    poisoned[0][1, 3] = np.nan
    with caplog.at_level(logging.WARNING, logger="regmpc"):
        actions, next_state = agent.predict(obs, state=poisoned)
    assert np.isfinite(actions).all() and np.isfinite(next_state[0]).all()
    assert "non-finite plans for 1 of 2 envs" in caplog.text


# ----------------------------------------------------------------------------- 5: the command line
@pytest.fixture
def config(tmp_path):
    path = tmp_path / "tiny.yml"
    path.write_text(
        "Pendulum-v1:\n  horizon: 5\n  planner_kwargs: {population_size: 16, n_elites: 4}\n  model_epochs: 1\n"
        "  learning_starts: 100\n  dynamics_kwargs: {hidden_sizes: [16]}\n  regularizer_kwargs: {hidden_sizes: [16]}\n"
    )
    return path


def bad_archives(tmp_path):
    agent = RegularizedMPC("Pendulum-v1", **TINY_AGENT)
    agent.save(tmp_path / "good.zip")
    with zipfile.ZipFile(tmp_path / "good.zip") as good:
        entries = {name: good.read(name) for name in good.namelist()}
    for name, changed in (("list.zip", {"data": json.dumps([1, 2]).encode()}), ("noweights.zip", {"policy.pth": None})):
        with zipfile.ZipFile(tmp_path / name, "w") as archive:
            for entry, content in {**entries, **changed}.items():
                if content is not None:
                    archive.writestr(entry, content)


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["train", "--env", "Pendulum-v1", "-conf", "{conf}", "--save", "/proc/forbidden/agent.zip"], "cannot write"),
        (["train", "--env", "Pendulum-v1", "-conf", "{conf}", "-f", "/proc/forbidden"], "cannot write"),
        (["train", "--env", "Pendulum-v1", "-conf", "{conf}", "--timesteps", "0"], "--timesteps must be at least 1"),
        (["evaluate", "{tmp}/good.zip", "--env", "Pendulum-v1", "--episodes", "0"], "--episodes must be at least 1"),
        (["train", "--env", "Pendulum-v1", "--conf", "{tmp}/broken.yml"], "is not valid YAML"),
        (["train", "--env", "Pendulum-v1", "--conf", "{tmp}/scalar.yml"], "must be a mapping of settings"),
        (["evaluate", "{tmp}/list.zip", "--env", "Pendulum-v1"], "is a JSON list"),
        (["evaluate", "{tmp}/noweights.zip", "--env", "Pendulum-v1"], "no 'policy.pth'"),
    ],
)
def test_the_command_line_fails_early_with_one_line(arguments, message, config, tmp_path, capsys):
    (tmp_path / "broken.yml").write_text("Pendulum-v1:\n  horizon: [5\n")
    (tmp_path / "scalar.yml").write_text("Pendulum-v1: 3\n")
    bad_archives(tmp_path)
    capsys.readouterr()
    filled = [a.format(conf=config, tmp=tmp_path) for a in arguments]
    assert main(filled) == 2
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("regmpc: error:") and message in err[0], err
    assert "Training" not in captured.out  # refused before a single step was spent


# ----------------------------------------------------------------------------- 6: settings that cannot work
@pytest.mark.parametrize(
    "settings, message",
    [
        (dict(reg_weight=-1.0), r"reg_weight must be a finite number >= 0"),
        (dict(model_epochs=0), r"model_epochs must be an integer in \[1, 100000\]"),
        (dict(model_val_fraction=1.0), r"model_val_fraction must be in \[0, 1\)"),
        (dict(model_val_fraction=-0.1), r"model_val_fraction must be in \[0, 1\)"),
        (dict(buffer_size=0), r"buffer_size must be an integer in \[1, 100000000\]"),
        (dict(batch_size=0), r"batch_size must be an integer in \[1, 1000000\]"),
        (dict(learning_rate=-1e-3), r"learning_rate \(or a schedule\) must be a finite number > 0"),
        (
            dict(regularizer_kwargs=dict(window=9, hidden_sizes=[32, 32])),
            r"window \(9 steps\) is longer than the horizon \(8\)",
        ),
    ],
)
def test_settings_that_cannot_work_are_refused_at_construction(settings, message):
    with pytest.raises(ValueError, match=message):
        RegularizedMPC("Pendulum-v1", **{**TINY_AGENT, **settings})


def test_a_misspelt_keyword_names_the_nearest_setting_and_all_accepted():
    said = r"'epochs' \(did you mean 'model_epochs'\?\); it accepts env, planner, .*, regularizer_epochs,"
    with pytest.raises(TypeError, match=said):
        RegularizedMPC("Pendulum-v1", epochs=3)
    with pytest.raises(ValueError, match=r"'population' \(did you mean 'population_size'\?\); it accepts population_size"):
        RegularizedMPC("Pendulum-v1", planner_kwargs=dict(population=50))


# ----------------------------------------------------------------------------- 7: the reactor
def test_reactor_shutdown_is_flagged_and_final():
    env = TwoPhaseReactorEnv()
    env.reset(seed=0)
    for _ in range(300):
        _, _, terminated, _, info = env.step(np.array([100.0, 100.0, 0.0]))  # full feeds, purge shut: pressure rises
        if terminated:
            break
    assert terminated and info["shutdown"] and info["pressure"] >= SHUTDOWN_PRESSURE
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.array([50.0, 50.0, 50.0]))
    _, info = env.reset(seed=1)
    assert info["shutdown"] is False


def test_random_setpoints_reward_follows_the_episode_targets():
    env = TwoPhaseReactorEnv("random_setpoints")
    reward_fn, _ = env.torch_reward_functions()
    for seed in (3, 4):
        obs, info = env.reset(seed=seed)
        np.testing.assert_allclose(obs[10:], info["targets"])
        next_obs, reward, *_ = env.step(np.array([60.0, 80.0, 20.0]))
        planned = reward_fn(*(torch.as_tensor(x)[None] for x in (obs, np.array([60.0, 80.0, 20.0]), next_obs)))
        assert float(planned) == pytest.approx(reward)


def test_resuming_from_a_mid_episode_checkpoint_never_joins_two_episodes(tmp_path):
    from stable_baselines3.common.callbacks import CheckpointCallback

    settings = {**TINY_AGENT, "regularizer_kwargs": dict(window=3, hidden_sizes=[32, 32])}
    agent = RegularizedMPC(short_pendulum(), **settings, seed=0)
    checkpoint = CheckpointCallback(save_freq=70, save_path=str(tmp_path), name_prefix="run", save_replay_buffer=True)
    agent.learn(100, callback=checkpoint)  # the checkpoint at step 70 is 20 steps into the second episode
    resumed = RegularizedMPC.load(tmp_path / "run_70_steps.zip", env=short_pendulum())
    assert not (tmp_path / "run_replay_buffer_70_steps.pkl").exists()  # not a pickle, so not named like one
    assert zipfile.is_zipfile(tmp_path / "run_replay_buffer_70_steps.npz")
    resumed.load_replay_buffer(tmp_path / "run_replay_buffer_70_steps.pkl")  # the name SB3's callback gives finds it
    resumed.learn(30, reset_num_timesteps=False)
    starts = resumed.replay_buffer._window_index(3)[:, 0]
    # The checkpoint ran before step 70 was stored: stored steps 50..68 are the cut episode, 69.. the
    # episode after the reset; they share no window, while windows up to the cut are kept.
    assert resumed.replay_buffer.size() == 69 + 50 and 66 in starts
    assert not any(start in (67, 68) for start in starts)


# ----------------------------------------------------------------------------- 8: deterministic predict
@pytest.mark.parametrize("planner", ["cem", "adam", "mppi", "icem", "random"])
def test_deterministic_predict_gives_the_same_action_for_the_same_observation(planner):
    settings = {**TINY_AGENT, "planner": planner, "planner_kwargs": small_planner(planner)}
    agent = RegularizedMPC("Pendulum-v1", **settings, seed=5)
    obs = np.array([[0.6, 0.8, -0.5], [-1.0, 0.0, 0.3]], dtype=np.float32)
    first, _ = agent.predict(obs, deterministic=True)
    torch.manual_seed(999)  # the global generator does not matter
    again, _ = agent.predict(obs, deterministic=True)
    np.testing.assert_array_equal(first, again)
    twins = [RegularizedMPC("Pendulum-v1", **settings, seed=5) for _ in range(2)]
    for twin in twins:
        twin.policy.load_state_dict(agent.policy.state_dict())
    first_stream, second_stream = ([twin.predict(obs)[0] for _ in range(3)] for twin in twins)
    np.testing.assert_array_equal(first_stream, second_stream)  # not deterministic, but reproducible


def test_deterministic_steps_of_an_episode_draw_afresh():
    # Up to 0.5.0 every deterministic call replayed the planning seed's draws, at every step of an
    # episode (on Reacher a CEM + DAE agent's evaluation fell from about -53 to -122 that way).
    agent = RegularizedMPC("Pendulum-v1", **TINY_AGENT, seed=5)
    here, there = np.array([0.6, 0.8, -0.5], dtype=np.float32), np.array([-1.0, 0.0, 0.3], dtype=np.float32)
    seeds = []
    for obs in (here, there, here):
        agent.predict(obs, deterministic=True)
        seeds.append(agent.policy.generator.initial_seed())
    assert seeds[0] != seeds[1] and seeds[0] == seeds[2]
    other_seed = RegularizedMPC("Pendulum-v1", **TINY_AGENT, seed=6)
    other_seed.predict(here, deterministic=True)
    assert other_seed.policy.generator.initial_seed() != seeds[0]
