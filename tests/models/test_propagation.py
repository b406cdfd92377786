import pytest
import torch

from regmpc.models import ProbabilisticDynamics, StatelessStep
from regmpc.models.propagation import ParticleStep, check_propagation
from regmpc.planning.objective import ParticleObjective, TrajectoryObjective


def member_offset_ensemble(members: int = 3) -> ProbabilisticDynamics:
    """Member e predicts a change of exactly e (all weights zero, negligible variance)."""
    model = ProbabilisticDynamics(1, 1, hidden_sizes=(4,), ensemble_size=members)
    with torch.no_grad():
        for weight in model.net.weights:
            weight.zero_()
        for bias in model.net.biases:
            bias.zero_()
        model.net.biases[-1][:, 0, 0] = torch.arange(members, dtype=torch.float32)  # the mean head
        model.net.biases[-1][:, 0, 1] = -100.0  # log-variance far below the bounds
        model.min_logvar.fill_(-40.0)
    return model


def rollout(step, rows: int, steps: int) -> torch.Tensor:
    obs = torch.zeros(rows, 1)
    with torch.no_grad():
        for _ in range(steps):
            obs, _ = step(obs, torch.zeros(rows, 1))
    return obs[:, 0]


def test_ts_inf_keeps_each_particle_on_one_member():
    final = rollout(ParticleStep(member_offset_ensemble(), "ts_inf", 6), rows=12, steps=5)
    expected = 5.0 * (torch.arange(12) % 3)  # particle p always used member p % 3
    torch.testing.assert_close(final, expected.float(), atol=1e-4, rtol=0)


def test_ts1_reshuffles_members_every_step():
    torch.manual_seed(0)
    final = rollout(ParticleStep(member_offset_ensemble(), "ts1", 6), rows=12, steps=8)
    fixed = 8.0 * (torch.arange(12) % 3)
    assert not torch.allclose(final, fixed.float(), atol=1e-3)
    # Each step still gives every member two of each candidate's six particles.
    torch.testing.assert_close(final.reshape(2, 6).sum(1), torch.full((2,), 8.0 * 6), atol=1e-3, rtol=0)


def test_expectation_is_the_member_mean():
    final = rollout(ParticleStep(member_offset_ensemble(), "expectation", 1), rows=4, steps=3)
    torch.testing.assert_close(final, torch.full((4,), 3.0), atol=1e-5, rtol=0)  # mean of 0, 1, 2 per step


def test_particle_objective_averages_particles():
    def reward(obs, action, next_obs):
        return next_obs[:, 0]

    inner = TrajectoryObjective(torch.zeros(2, 1), StatelessStep(ParticleStep(member_offset_ensemble(), "ts_inf", 3)), reward)
    returns, info = ParticleObjective(inner, 3)(torch.zeros(2, 4, 2, 1))
    assert returns.shape == (2, 4) and info["rewards"].shape == (2, 4, 2)
    torch.testing.assert_close(returns, torch.full((2, 4), 3.0), atol=1e-4, rtol=0)  # (1 + 2) mean over members 0, 1, 2


def test_inconsistent_settings_are_rejected():
    with pytest.raises(ValueError, match="multiple of ensemble_size"):
        check_propagation("ts_inf", 7, 5)
    with pytest.raises(ValueError, match="propagation"):
        check_propagation("ts_2", 5, 5)
    check_propagation("expectation", 7, 5)
