import torch

from regmpc.models import DenoisingAutoencoder
from regmpc.planning.open_loop import optimize_open_loop


def test_reduces_the_cost_and_respects_bounds():
    target = torch.linspace(-2, 2, 20).reshape(1, 20, 1)

    def cost_fn(plan):
        return ((plan - target) ** 2).sum((1, 2)), {}

    initial = torch.zeros(2, 20, 1)
    plan, result = optimize_open_loop(cost_fn, initial, -torch.ones(1), torch.ones(1), iterations=400, learning_rate=0.05)
    assert (plan >= -1).all() and (plan <= 1).all()
    assert (result["cost"] < cost_fn(initial)[0]).all()
    torch.testing.assert_close(plan[0], target[0].clamp(-1, 1), atol=0.02, rtol=0)
    assert result["history"].shape == (401, 2)


def test_penalty_moves_the_plan_toward_the_data():
    # The data only hold windows of small, slowly varying controls; the cost wants +1 everywhere.
    dae = DenoisingAutoencoder(1, 1, window=3, hidden_sizes=(32, 32), noise_std=0.3)
    walk = torch.cumsum(0.05 * torch.randn(400, 12), 1).clamp(-0.3, 0.3)
    pairs = torch.stack([torch.zeros_like(walk), walk], -1)
    dae.fit(pairs.unfold(1, 3, 1).permute(0, 1, 3, 2).reshape(-1, 3, 2), epochs=20, batch_size=128, learning_rate=3e-3)
    weights = torch.tensor([0.0, 3.0])

    def cost_fn(plan):
        penalty = dae.penalty(torch.zeros(2, 12, 1), plan)
        return ((plan - 1.0) ** 2).sum((1, 2)) + weights * penalty, {}

    plan, _ = optimize_open_loop(
        cost_fn, torch.zeros(2, 12, 1), -torch.ones(1), torch.ones(1), iterations=300, learning_rate=0.05
    )
    assert plan[1].mean() < plan[0].mean() - 0.2


def test_non_finite_costs_do_not_crash():
    def cost_fn(plan):
        cost = (plan**2).sum((1, 2))
        return torch.where(plan[:, 0, 0] > 0.5, torch.full_like(cost, float("nan")), cost), {}

    initial = torch.tensor([0.9, 0.3]).reshape(2, 1, 1).expand(2, 3, 1)
    plan, result = optimize_open_loop(cost_fn, initial, -torch.ones(1), torch.ones(1), 50, 0.1)
    assert torch.isfinite(plan).all()
    assert result["cost"][0] == float("inf")  # never finite: kept, and reported as infinitely bad
    assert result["cost"][1] < 0.01  # the finite row descends unharmed
