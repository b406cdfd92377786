import math

import pytest
import torch

from regmpc.models import DenoisingAutoencoder, GaussianDensity


def _circle(n: int) -> torch.Tensor:
    angle = torch.rand(n) * 2 * math.pi
    return torch.stack([torch.cos(angle), torch.sin(angle)], dim=1)


def test_dae_points_back_toward_the_data_manifold():
    # Pairs (o, a) on the unit circle: the DAE's g(x) - x must point radially toward the circle.
    data = _circle(4000)
    dae = DenoisingAutoencoder(1, 1, window=1, hidden_sizes=(64, 64), noise_std=0.2)
    dae.fit(data.unsqueeze(1), epochs=60, batch_size=128, learning_rate=3e-3)
    angles = torch.linspace(0, 2 * math.pi, 16)
    direction = torch.stack([torch.cos(angles), torch.sin(angles)], dim=1)
    with torch.no_grad():
        for radius, sign in ((1.4, -1.0), (0.6, 1.0)):
            points = dae.normalizer.normalize(radius * direction)
            step = dae.denoise(points) - points
            radial = (step * points).sum(-1)  # the data are centred, so `points` is the outward direction
            assert (sign * radial > 0).float().mean() >= 0.9, f"radius {radius}"
        on = dae.penalty(direction.unsqueeze(1)[:, :, :1], direction.unsqueeze(1)[:, :, 1:])
        off = dae.penalty(1.5 * direction.unsqueeze(1)[:, :, :1], 1.5 * direction.unsqueeze(1)[:, :, 1:])
    assert off.mean() > 3 * on.mean()


def test_dae_stop_gradient_keeps_value_and_changes_gradient():
    dae = DenoisingAutoencoder(2, 1, window=2, hidden_sizes=(16,), noise_std=0.1)
    dae.fit(torch.randn(200, 2, 3), epochs=2, batch_size=64)
    obs = torch.randn(4, 5, 2, requires_grad=True)
    act = torch.randn(4, 5, 1)
    full = dae.penalty(obs, act)
    (grad_full,) = torch.autograd.grad(full.sum(), obs)
    dae.stop_gradient = True
    stopped = dae.penalty(obs, act)
    (grad_stopped,) = torch.autograd.grad(stopped.sum(), obs)
    assert torch.allclose(full, stopped)
    assert not torch.allclose(grad_full, grad_stopped)


def test_penalty_sums_windows_in_time_order_and_respects_mask():
    gaussian = GaussianDensity(1, 1, window=2)
    gaussian.fit(torch.randn(500, 2, 2))
    obs = torch.randn(3, 6, 1)
    act = torch.randn(3, 6, 1)
    total = gaussian.penalty(obs, act)
    pairs = gaussian.normalizer.normalize(torch.cat([obs, act], -1))
    by_hand = sum(gaussian._window_penalty(pairs[:, t : t + 2].reshape(3, 4)) for t in range(5))
    assert torch.allclose(total, by_hand, atol=1e-5)
    mask = torch.ones(3, 6)
    mask[:, 4:] = 0.0  # windows ending at steps 4 and 5 do not count
    masked = gaussian.penalty(obs, act, mask)
    assert torch.allclose(
        masked, sum(gaussian._window_penalty(pairs[:, t : t + 2].reshape(3, 4)) for t in range(3)), atol=1e-5
    )


def test_gaussian_penalty_is_the_negative_log_density():
    data = torch.randn(5000, 1, 3) * torch.tensor([1.0, 2.0, 0.5]) + torch.tensor([0.5, -1.0, 2.0])
    gaussian = GaussianDensity(2, 1, window=1)
    gaussian.fit(data)
    x = data[:10, 0]
    z = gaussian.normalizer.normalize(x)
    var = gaussian.log_var.exp()
    expected = 0.5 * (((z - gaussian.window_mean) ** 2) / var + torch.log(2 * math.pi * var)).sum(-1)
    assert torch.allclose(gaussian.penalty(x[:, None, :2], x[:, None, 2:]), expected, atol=1e-5)


def test_bad_settings_are_rejected():
    with pytest.raises(ValueError, match="window"):
        GaussianDensity(2, 1, window=0)
    with pytest.raises(ValueError, match="noise"):
        DenoisingAutoencoder(2, 1, noise_std=0.0)
    with pytest.raises(ValueError, match="shape"):
        GaussianDensity(2, 1, window=2).fit(torch.zeros(10, 3, 3))
