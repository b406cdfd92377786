"""Gaussian noise with a power-law spectrum along time (Pinneri et al. 2020's "colored noise")."""

from __future__ import annotations

import torch


def colored_noise(shape: tuple[int, ...], beta: float, dtype: torch.dtype = torch.float32, device: torch.device | None = None):
    """Unit-variance Gaussian samples whose power spectral density along dim -2 falls as 1 / f**beta.

    ``beta`` 0 is white noise; 1 pink; 2 red (Brownian-like), smoother action sequences.

    :param shape: (..., T, A): T time steps of A independent channels.
    :return: tensor of ``shape``; every entry has variance 1 (exactly, in distribution).
    """
    *batch, steps, channels = shape
    frequencies = torch.fft.rfftfreq(steps, dtype=torch.float64)
    # The zero frequency would get infinite power; it takes the lowest nonzero frequency's, as the
    # reference implementation (colorednoise.powerlaw_psd_gaussian) does.
    frequencies[0] = frequencies[1] if steps > 1 else 1.0
    amplitude = frequencies ** (-beta / 2.0)
    # x_t = (X_0 + 2 sum_k Re(X_k e^(2 pi i k t / T)) + X_Nyquist (-1)^t) / T: the inner bins count
    # four times (twice the amplitude); zero frequency and (even T) Nyquist once, real part only.
    weight = torch.full_like(amplitude, 4.0)
    weight[0] = 1.0
    if steps % 2 == 0:
        weight[-1] = 1.0
    std = (weight * amplitude**2).sum().sqrt() / steps
    spectrum = torch.randn((*batch, channels, frequencies.numel()), dtype=torch.complex64, device=device)
    spectrum[..., 0] = spectrum[..., 0].real.to(spectrum.dtype)
    if steps % 2 == 0:
        spectrum[..., -1] = spectrum[..., -1].real.to(spectrum.dtype)
    # torch's complex normal has E|z|^2 = 1 (each part variance 1/2); scale to variance 1 per part.
    spectrum = spectrum * (amplitude * 2**0.5).to(device=device, dtype=torch.float32)
    samples = torch.fft.irfft(spectrum, n=steps, dim=-1) / float(std)
    return samples.transpose(-1, -2).to(dtype).contiguous()
