import pytest
import torch

from regmpc.models import StatelessStep
from regmpc.planning import ICEMPlanner, TrajectoryObjective
from regmpc.planning.colored_noise import colored_noise

LOW, HIGH = -torch.ones(1), torch.ones(1)


def spectrum_slope(samples: torch.Tensor) -> float:
    """Least-squares slope of log mean periodogram against log frequency, zero frequency excluded."""
    steps = samples.shape[-2]
    power = torch.fft.rfft(samples.double(), dim=-2).abs().pow(2).mean(dim=(*range(samples.dim() - 2), -1))
    frequencies = torch.fft.rfftfreq(steps, dtype=torch.float64)
    x, y = frequencies[1:-1].log(), power[1:-1].log()
    x = x - x.mean()
    return float((x * (y - y.mean())).sum() / (x * x).sum())


@pytest.mark.parametrize("beta", [0.0, 1.0, 2.0, 2.5])
def test_colored_noise_has_the_requested_spectrum_slope_and_unit_variance(beta):
    torch.manual_seed(0)
    samples = colored_noise((3000, 128, 2), beta)
    assert samples.shape == (3000, 128, 2)
    assert spectrum_slope(samples) == pytest.approx(-beta, abs=0.1)
    assert samples.var().item() == pytest.approx(1.0, abs=0.05)


def test_colored_noise_channels_are_independent_and_short_sequences_work():
    samples = colored_noise((20000, 5, 2), 2.0)
    correlation = torch.corrcoef(samples[:, 2].T)[0, 1]
    assert abs(correlation.item()) < 0.05
    assert colored_noise((3, 1, 2), 2.0).shape == (3, 1, 2)


class CountingObjective:
    """Records how many candidates each call evaluated, and the candidates themselves."""

    def __init__(self, objective):
        self.objective, self.sizes, self.calls = objective, [], []

    def __call__(self, actions):
        self.sizes.append(actions.shape[1])
        self.calls.append(actions.clone())
        return self.objective(actions)


def integrator(obs, action):
    return obs + action, None


def reach_two(obs, action, next_obs):
    return -((next_obs[:, 0] - 2.0) ** 2)


def test_population_decays_as_configured_and_elites_are_reused():
    planner = ICEMPlanner(population_size=100, n_elites=10, iterations=4, decay=2.0, keep_elites=0.3)
    objective = CountingObjective(TrajectoryObjective(torch.zeros(2, 1), StatelessStep(integrator), reach_two))
    previous = torch.full((2, 3, 5, 1), 0.7)
    _, info = planner.plan(objective, torch.zeros(2, 5, 1), LOW, HIGH, previous_elites=previous)
    kept = 3  # ceil(0.3 * 10)
    # sampled 100, 50, 25 -> floor at 2 K = 20, 20; plus 3 carried elites each time, plus the mean last.
    assert objective.sizes == [100 + kept, 50 + kept, 25 + kept, 20 + kept + 1]
    first = objective.calls[0]
    assert torch.equal(first[:, 100:, :-1], previous[:, :, :-1])  # last step's elites, as passed in
    for iteration in range(1, 4):
        before, after = objective.calls[iteration - 1], objective.calls[iteration]
        returns, _ = objective.objective(before)
        best = before[torch.arange(2)[:, None], returns.topk(kept, dim=1).indices]
        start = after.shape[1] - kept - (1 if iteration == 3 else 0)  # the mean comes last in the last one
        assert torch.equal(after[:, start : start + kept], best)
    assert info["elites"].shape == (2, kept, 5, 1)


def test_returns_the_best_sequence_evaluated_and_finds_the_optimum():
    planner = ICEMPlanner(population_size=300, n_elites=10, iterations=6)
    objective = CountingObjective(TrajectoryObjective(torch.zeros(3, 1), StatelessStep(integrator), reach_two))
    plan, info = planner.plan(objective, torch.zeros(3, 5, 1), LOW, HIGH)
    assert (plan >= -1).all() and (plan <= 1).all()
    returns, _ = objective.objective(plan.unsqueeze(1))
    best_seen = torch.cat([objective.objective(c)[0] for c in objective.calls], dim=1).max(dim=1).values
    torch.testing.assert_close(returns[:, 0], best_seen)
    assert (returns > -1.1).all()  # the optimum is -1
    assert not info["failed"].any()


def test_bad_icem_settings_are_rejected():
    with pytest.raises(ValueError, match="decay"):
        ICEMPlanner(decay=0.5)
    with pytest.raises(ValueError, match="n_elites"):
        ICEMPlanner(population_size=5, n_elites=10)
