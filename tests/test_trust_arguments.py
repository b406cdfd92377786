"""Arguments and calls that cannot work, second round (issue 45): settings of the wrong type, threads
sharing one agent, and environment actions out of range; each case once failed on 0.5.4."""

import threading

import gymnasium as gym
import numpy as np
import pytest

from regmpc import RegularizedMPC
from tests.helpers import TINY_AGENT


# ----------------------------------------------------------------------------- 10: arguments
@pytest.mark.parametrize(
    "settings, message",
    [
        (dict(reg_weight="abc"), r"reg_weight must be a finite number >= 0, got 'abc'"),
        (dict(horizon="5"), r"horizon must be an integer in \[1, 1000\], got '5'"),
        (dict(horizon=5.5), r"horizon must be an integer in \[1, 1000\], got 5.5"),
        (dict(batch_size=2.5), r"batch_size must be an integer in \[1, 1000000\], got 2.5"),
        (dict(model_epochs=True), r"model_epochs must be an integer in \[1, 100000\], got True"),
        (dict(n_particles=0), r"n_particles must be an integer in \[1, 1000\], got 0"),
        (dict(seed=-1), r"seed must be an integer in \[0, 4294967295\], got -1"),
        (dict(learning_rate="fast"), r"learning_rate \(or a schedule\) must be a finite number > 0, got 'fast'"),
        (dict(planner=3), r"planner must be a name \(a string\), got 3"),
        (dict(planner_kwargs=dict(iterations=2.5)), r"planner_kwargs for planner='cem': iterations must be an integer in"),
        (dict(planner_kwargs=dict(momentum="x")), r"planner_kwargs for planner='cem': momentum must be a finite number"),
        (dict(regularizer_kwargs=dict(stop_gradient="yes")), r"regularizer_kwargs.*stop_gradient must be true or false"),
        (dict(action_noise=0.1), r"action_noise must be an SB3 ActionNoise"),
    ],
)
def test_a_setting_of_the_wrong_type_is_refused_with_what_is_accepted(settings, message):
    with pytest.raises(ValueError, match=message):
        RegularizedMPC("Pendulum-v1", **{**TINY_AGENT, **settings})


def test_learn_refuses_a_negative_budget_and_a_missing_environment(tmp_path):
    agent = RegularizedMPC("Pendulum-v1", **TINY_AGENT)
    with pytest.raises(ValueError, match=r"total_timesteps must be an integer >= 0, got -5"):
        agent.learn(-5)
    agent.save(tmp_path / "agent.zip")
    with pytest.raises(ValueError, match=r"no environment to learn in .*set_env"):
        RegularizedMPC.load(tmp_path / "agent.zip").learn(10)


def test_a_dict_space_is_told_what_regmpc_takes():
    class DictObservation(gym.ObservationWrapper):
        def __init__(self, env):
            super().__init__(env)
            self.observation_space = gym.spaces.Dict({"state": env.observation_space})

        def observation(self, observation):
            return {"state": observation}

    with pytest.raises(ValueError, match=r"supports Box .* the observation space is Dict\. Flatten it") as raised:
        RegularizedMPC(DictObservation(gym.make("Pendulum-v1")), **TINY_AGENT)
    assert "MultiInputPolicy" not in str(raised.value)


def test_predict_on_an_empty_batch_says_so():
    agent = RegularizedMPC("Pendulum-v1", **TINY_AGENT)
    with pytest.raises(ValueError, match=r"predict got an empty batch of observations \(0, 3\)"):
        agent.predict(np.zeros((0, 3), dtype=np.float32))


# ----------------------------------------------------------------------------- 6: threads
def test_deterministic_predicts_from_threads_equal_the_same_calls_in_turn():
    agent = RegularizedMPC("Pendulum-v1", **TINY_AGENT, seed=3)
    rng = np.random.default_rng(0)
    observations = [rng.uniform(-1, 1, size=3).astype(np.float32) for _ in range(40)]
    in_turn = [agent.predict(obs, deterministic=True)[0] for obs in observations]
    from_threads: list = [None] * len(observations)

    def work(indices):
        for index in indices:
            from_threads[index] = agent.predict(observations[index], deterministic=True)[0]

    threads = [threading.Thread(target=work, args=(range(k, len(observations), 4),)) for k in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert sum(not np.array_equal(a, b) for a, b in zip(in_turn, from_threads)) == 0


# ----------------------------------------------------------------------------- 8: actions
@pytest.mark.parametrize("env_id", ["regmpc/HalfCheetahDisplacement-v5", "regmpc/AntGear30-v5", "regmpc/CartpoleSwingup-v0"])
def test_an_environment_of_the_project_rejects_nan_and_clips_out_of_range_actions(env_id):
    env, twin = gym.make(env_id), gym.make(env_id)
    env.reset(seed=0)
    twin.reset(seed=0)
    shape = env.action_space.shape
    with pytest.raises(ValueError, match="non-finite action"):
        env.unwrapped.step(np.full(shape, np.nan))
    huge = env.unwrapped.step(np.full(shape, 1e6))
    clipped = twin.unwrapped.step(np.broadcast_to(env.action_space.high, shape).astype(np.float64))
    np.testing.assert_array_equal(huge[0], clipped[0])
    assert huge[1] == clipped[1]
