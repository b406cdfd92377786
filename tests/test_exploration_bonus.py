"""exploration_bonus: training plans gain the spread of their particles (where an ensemble's members
disagree), evaluations plan without it; the spread is measured as documented; the setting is
checked, saved, and changes live."""

from typing import Any

import pytest
import torch

from regmpc import RegularizedMPC
from regmpc.planning.objective import ParticleObjective
from tests.helpers import TINY_AGENT, short_pendulum

ENSEMBLE = dict(dynamics_kwargs=dict(hidden_sizes=[32, 32], ensemble_size=2), n_particles=2, propagation="ts_inf")


class FixedRollout:
    """An inner objective whose particles end where ``states`` (B, N * P, H + 1, O) says, each returning 1."""

    compiles_recorded_calls = False

    def __init__(self, states: torch.Tensor, alive: torch.Tensor | None = None) -> None:
        self.states, self.alive = states, alive

    def __call__(self, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]:
        rows = self.states.shape[:2]
        info = {"observations": self.states, "rewards": torch.ones(*rows, 1), "penalty": None, "alive": self.alive}
        return torch.ones(rows), info


def test_the_bonus_is_the_particles_variance_in_the_given_units_summed_over_the_horizon():
    # One start state, 2 candidates x 2 particles, 2 predicted steps of a 2-entry observation.
    start = torch.zeros(2)
    together = torch.stack([start, torch.tensor([1.0, 1.0]), torch.tensor([2.0, 2.0])])
    apart = [torch.stack([start, torch.tensor([-1.0, 0.0]), torch.tensor([-2.0, 0.0])])]
    apart.append(torch.stack([start, torch.tensor([1.0, 0.0]), torch.tensor([2.0, 0.0])]))
    states = torch.stack([together, together, *apart]).unsqueeze(0)  # (1, 4, 3, 2)
    actions = torch.zeros(1, 2, 2, 1)
    plain, info = ParticleObjective(FixedRollout(states), 2)(actions)
    torch.testing.assert_close(plain, torch.ones(1, 2))
    bonus, _ = ParticleObjective(FixedRollout(states), 2, spread_bonus=3.0)(actions)
    # Candidate 1's particles: variance 1 then 4 in the first entry, 0 in the second: (1 + 4) / 2 = 2.5 a candidate.
    torch.testing.assert_close(bonus, torch.tensor([[1.0, 1.0 + 3.0 * 2.5]]))
    scaled, scaled_info = ParticleObjective(FixedRollout(states), 2, 3.0, spread_scale=torch.tensor([2.0, 1.0]))(actions)
    torch.testing.assert_close(scaled, torch.tensor([[1.0, 1.0 + 3.0 * 2.5 / 4]]))
    torch.testing.assert_close(scaled_info["rewards"], info["rewards"])  # the reported rewards are the model's alone
    # One of candidate 1's particles terminates at the first step: its second state counts half.
    alive = torch.tensor([[[1.0, 1.0], [1.0, 1.0], [1.0, 0.0], [1.0, 1.0]]])
    masked, _ = ParticleObjective(FixedRollout(states, alive), 2, spread_bonus=3.0)(actions)
    torch.testing.assert_close(masked, torch.tensor([[1.0, 1.0 + 3.0 * (0.5 + 2.0 * 0.5)]]))


def test_training_plans_explore_and_evaluations_do_not():
    agent = RegularizedMPC(short_pendulum(10), **{**TINY_AGENT, **ENSEMBLE}, exploration_bonus=1.0, seed=0)
    agent.learn(20)  # a random episode, a fit, a planned episode
    assert "plan_spread" not in agent.episode_history[0] and agent.episode_history[1]["plan_spread"] > 0
    policy, obs = agent.policy, torch.zeros(1, 3)
    actions = torch.rand(1, 6, agent.horizon, 1, generator=torch.Generator().manual_seed(1)) * 2 - 1
    returns = {}
    for exploring in (False, True):
        policy.seed_planning(3)  # the same particles' draws for both
        returns[exploring], _ = policy.objective(obs, exploring=exploring)(actions)
    assert (returns[True] > returns[False]).all()

    seen = []
    objective = policy.objective
    policy.objective = lambda *args, **kwargs: seen.append(args[4]) or objective(*args, **kwargs)  # type: ignore[method-assign]
    agent.predict(obs[0].numpy(), deterministic=True)
    agent.predict(obs[0].numpy(), deterministic=False)
    assert seen == [False, True]


def test_the_bonus_is_checked_saved_and_changes_live(tmp_path):
    with pytest.raises(ValueError, match="exploration_bonus rewards the spread of a candidate's particles, which needs"):
        RegularizedMPC("Pendulum-v1", **TINY_AGENT, exploration_bonus=0.5)
    with pytest.raises(ValueError, match="exploration_bonus"):
        RegularizedMPC("Pendulum-v1", **{**TINY_AGENT, **ENSEMBLE}, exploration_bonus=-1.0)
    agent = RegularizedMPC("Pendulum-v1", **{**TINY_AGENT, **ENSEMBLE}, exploration_bonus=0.5)
    agent.save(tmp_path / "a")
    loaded = RegularizedMPC.load(tmp_path / "a.zip")
    assert loaded.exploration_bonus == 0.5 and loaded.policy.settings.exploration_bonus == 0.5
    loaded.exploration_bonus = 2.0
    assert loaded.policy.settings.exploration_bonus == 2.0
    assert RegularizedMPC("Pendulum-v1", **TINY_AGENT).exploration_bonus == 0.0  # the paper: none


def test_the_return_std_bonus_is_the_particles_return_spread_and_has_a_gradient_where_they_agree():
    states = torch.zeros(1, 4, 3, 1)  # 2 candidates x 2 particles, 2 predicted steps
    rewards = torch.tensor([[[1.0, 1.0], [1.0, 1.0], [0.0, 1.0], [2.0, 3.0]]])  # returns 2, 2 | 1, 5

    class Rollout(FixedRollout):
        def __call__(self, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]:
            returns, info = super().__call__(actions)
            return returns, {**info, "rewards": rewards * actions.mean()}

    actions = torch.ones(1, 2, 2, 1, requires_grad=True)
    bonus, info = ParticleObjective(Rollout(states), 2, 0.5, spread_measure="return_std")(actions)
    # Candidate 1's particles agree (spread 0, clamped to 1e-6); candidate 2's return 1 and 5: std 2.
    torch.testing.assert_close(bonus.detach(), torch.tensor([[1.0, 1.0 + 0.5 * 2.0]]), atol=1e-5, rtol=0)
    torch.testing.assert_close(info["spread"].detach(), torch.tensor([[1e-6, 2.0]]), atol=1e-5, rtol=0)
    bonus.sum().backward()
    assert actions.grad is not None and torch.isfinite(actions.grad).all()
    with pytest.raises(ValueError, match="spread_measure must be one of"):
        ParticleObjective(Rollout(states), 2, 0.5, spread_measure="novelty")


def test_the_measure_is_checked_saved_and_changes_live(tmp_path):
    with pytest.raises(ValueError, match=r"exploration_measure must be one of \('state_spread', 'return_std'\)"):
        RegularizedMPC("Pendulum-v1", **{**TINY_AGENT, **ENSEMBLE}, exploration_measure="novelty")
    settings = {**TINY_AGENT, **ENSEMBLE, "exploration_bonus": 1.0, "exploration_measure": "return_std"}
    agent = RegularizedMPC("Pendulum-v1", **settings)
    agent.save(tmp_path / "a")
    loaded = RegularizedMPC.load(tmp_path / "a.zip")
    assert loaded.policy.settings.exploration_measure == "return_std"
    objective = loaded.policy.objective(torch.zeros(1, 3), exploring=True)
    assert isinstance(objective, ParticleObjective) and objective.spread_measure == "return_std"
    loaded.exploration_measure = "state_spread"
    assert loaded.policy.objective(torch.zeros(1, 3), exploring=True).spread_measure == "state_spread"  # type: ignore[union-attr]
    assert RegularizedMPC("Pendulum-v1", **TINY_AGENT).exploration_measure == "state_spread"
