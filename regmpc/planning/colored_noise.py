"""Gaussian noise with a power-law spectrum along time (Pinneri et al. 2020's "colored noise")."""

from __future__ import annotations

import functools

import torch


@functools.lru_cache(maxsize=32)
def _spectrum_scale(steps: int, beta: float) -> torch.Tensor:
    """(F, 2) factors for the real and imaginary parts of each rfft bin that give irfft's output a
    1 / f**beta spectrum and unit variance, from real and imaginary parts drawn N(0, 1)."""
    frequencies = torch.fft.rfftfreq(steps, dtype=torch.float64)
    # The zero frequency would get infinite power; it takes the lowest nonzero frequency's, as the
    # reference implementation (colorednoise.powerlaw_psd_gaussian) does.
    frequencies[0] = frequencies[1] if steps > 1 else 1.0
    amplitude = frequencies ** (-beta / 2.0)
    # A real output ignores the imaginary part at zero frequency and (even T) at Nyquist.
    imaginary = torch.ones_like(amplitude)
    imaginary[0] = 0.0
    if steps % 2 == 0:
        imaginary[-1] = 0.0
    # x_t = (X_0 + 2 sum_k Re(X_k e^(2 pi i k t / T)) + X_Nyquist (-1)^t) / T: the inner bins count
    # four times (twice the amplitude, both parts); zero frequency and (even T) Nyquist once.
    weight = torch.full_like(amplitude, 4.0)
    weight[0] = 1.0
    if steps % 2 == 0:
        weight[-1] = 1.0
    std = (weight * amplitude**2).sum().sqrt() / steps
    return (torch.stack([amplitude, amplitude * imaginary], dim=-1) / std).float()


def colored_noise(
    shape: tuple[int, ...],
    beta: float,
    dtype: torch.dtype = torch.float32,
    device: torch.device | None = None,
    generator: torch.Generator | None = None,
):
    """Unit-variance Gaussian samples whose power spectral density along dim -2 falls as 1 / f**beta.

    ``beta`` 0 is white noise; 1 pink; 2 red (Brownian-like), smoother action sequences.

    :param shape: (..., T, A): T time steps of A independent channels.
    :return: tensor of ``shape``; every entry has variance 1 (exactly, in distribution).
    """
    *batch, steps, channels = shape
    scale = _spectrum_scale(steps, float(beta)).to(device)
    parts = torch.randn((*batch, channels, scale.shape[0], 2), device=device, generator=generator) * scale
    samples = torch.fft.irfft(torch.view_as_complex(parts), n=steps, dim=-1)
    return samples.transpose(-1, -2).to(dtype).contiguous()
