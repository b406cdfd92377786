"""Subnormal floats flushed to zero in every torch CPU thread while an agent fits or plans, and
each thread's own setting back afterwards."""

import platform

import gymnasium as gym
import numpy as np
import pytest
import torch

from regmpc import RegularizedMPC
from regmpc.common.denormals import flush_denormals, flushing_on_this_thread
from tests.helpers import small_planner, tiny_networks

pytestmark = pytest.mark.skipif(
    platform.machine().lower() not in ("x86_64", "amd64"), reason="FTZ / DAZ are x86 flags; elsewhere nothing is flushed"
)


@pytest.fixture
def two_threads():
    threads = torch.get_num_threads()
    torch.set_num_threads(2)
    yield
    torch.set_num_threads(threads)


def flushed_share() -> float:
    """The share of a large product of subnormals and ones that comes out zero: torch splits it
    between its threads, so 1.0 when every thread flushes, 0.0 when none does."""
    smallest_subnormal = torch.ones(1 << 20, dtype=torch.int32).view(torch.float32)  # no conversion a flag could flush
    return float((smallest_subnormal.mul(1.0) == 0).float().mean())


def test_every_thread_flushes_inside_and_none_after(two_threads):
    assert flushed_share() == 0.0 and not flushing_on_this_thread()
    with flush_denormals():
        assert flushed_share() == 1.0 and flushing_on_this_thread()
        with flush_denormals():
            pass
        assert flushed_share() == 1.0, "leaving an inner block must not end the outer one"
    assert flushed_share() == 0.0 and not flushing_on_this_thread()


def test_a_thread_that_flushed_before_still_flushes_after(two_threads):
    flushed_share()  # the pool's threads exist (a thread started later copies its starter's flags)
    torch.set_flush_denormal(True)  # this thread only, as torch's own switch does
    try:
        with flush_denormals():
            assert flushed_share() == 1.0
        assert flushing_on_this_thread() and 0.0 < flushed_share() < 1.0, "the other thread's share is not flushed again"
    finally:
        torch.set_flush_denormal(False)


def test_the_agent_fits_and_plans_flushing_and_leaves_the_setting_as_it_was():
    seen = {"reward": [], "fitting": []}

    def reward(obs, action, next_obs):
        seen["reward"].append(flushing_on_this_thread())
        return -((next_obs[..., 0] - 1.0) ** 2)

    env = gym.make("Pendulum-v1", max_episode_steps=20)
    agent = RegularizedMPC(
        env,
        horizon=4,
        planner_kwargs=small_planner("cem"),
        model_epochs=2,
        learning_starts=20,
        reward_fn=reward,
        seed=0,
        **tiny_networks([16]),
    )
    agent.learn(40)
    agent.predict(np.zeros(3, dtype=np.float32))
    agent.policy.dynamics.net.register_forward_hook(lambda *_: seen["fitting"].append(flushing_on_this_thread()))
    agent.train(gradient_steps=1, batch_size=32)
    assert seen["reward"] and all(seen["reward"]), "planning and the diagnostics call the reward"
    assert seen["fitting"] and all(seen["fitting"])
    assert not flushing_on_this_thread()
