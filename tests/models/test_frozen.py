"""Planning copies of the networks: float32 equals the model, bfloat16 stays close, copies follow the weights."""

import warnings

import pytest
import torch

from regmpc.models import DenoisingAutoencoder, ProbabilisticDynamics, frozen
from regmpc.models.frozen import CPU_AUTO, CPU_AUTO_AVX512_BF16, FLOAT32, FrozenMLP, Precision, resolve_planning_dtype

BFLOAT16 = Precision(torch.bfloat16)

OBS, ACT = 5, 2


def fitted_model(ensemble_size: int = 1, seed: int = 0) -> tuple[ProbabilisticDynamics, torch.Tensor, torch.Tensor]:
    """A model fitted on a smooth nonlinear system (so its weights are trained, not random), and its data."""
    generator = torch.Generator().manual_seed(seed)
    obs = torch.randn(2000, OBS, generator=generator) * torch.tensor([1.0, 2.0, 0.5, 3.0, 1.0])
    action = torch.rand(2000, ACT, generator=generator) * 2 - 1
    next_obs = obs + 0.1 * torch.tanh(obs.roll(1, -1)) + 0.2 * action.repeat(1, 3)[:, :OBS]
    torch.manual_seed(seed)
    model = ProbabilisticDynamics(OBS, ACT, hidden_sizes=[64, 64], ensemble_size=ensemble_size)
    model.fit(obs, action, next_obs, epochs=5, batch_size=128, generator=generator)
    return model, obs, action


@pytest.mark.parametrize("ensemble_size", [1, 3])
def test_the_float32_planning_network_is_the_model(ensemble_size):
    model, obs, action = fitted_model(ensemble_size)
    expected, _ = model(obs[:50], action[:50])
    planned, _ = model.mean_step(FLOAT32)(obs[:50], action[:50])
    torch.testing.assert_close(planned, expected, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("ensemble_size", [1, 3])
def test_a_bfloat16_rollout_stays_within_a_percent_of_float32(ensemble_size):
    """30 steps from 64 start states: states are accumulated in float32, so the bfloat16 hidden
    layers' rounding does not compound into drift."""
    model, obs, _ = fitted_model(ensemble_size)
    actions = torch.rand(30, 64, ACT, generator=torch.Generator().manual_seed(1)) * 2 - 1
    states = {}
    for dtype in (torch.float32, torch.bfloat16):
        step, state = model.mean_step(Precision(dtype)), obs[:64]
        with torch.no_grad():
            for action in actions:
                state, _ = step(state, action)
        assert state.dtype == torch.float32
        states[dtype] = state
    error = (states[torch.bfloat16] - states[torch.float32]).norm() / (states[torch.float32] - obs[:64]).norm()
    assert error < 0.01, f"relative error of the 30-step displacement {error:.4f}"


def test_the_bfloat16_dae_penalty_stays_within_two_percent_of_float32():
    windows = torch.randn(4000, 3, OBS + ACT)
    torch.manual_seed(0)
    dae = DenoisingAutoencoder(OBS, ACT, window=3, hidden_sizes=[64, 64], noise_std=0.2)
    dae.fit(windows, epochs=5, batch_size=128)
    obs_seq, act_seq = torch.randn(256, 10, OBS), torch.rand(256, 10, ACT) * 2 - 1
    with torch.no_grad():
        exact = dae.planning_penalty(FLOAT32).penalty(obs_seq, act_seq)
        rounded = dae.planning_penalty(BFLOAT16).penalty(obs_seq, act_seq)
    assert dae.planning_penalty(FLOAT32) is dae and rounded.dtype == torch.float32
    assert ((rounded - exact).abs() / exact).mean() < 0.02


def test_gradients_reach_the_actions_through_bfloat16_layers():
    model, obs, _ = fitted_model()
    actions = torch.zeros(8, ACT, requires_grad=True)
    with torch.enable_grad():
        next_obs, _ = model.mean_step(BFLOAT16)(obs[:8], actions)
        next_obs.sum().backward()
    assert actions.grad is not None and actions.grad.abs().sum() > 0 and actions.grad.dtype == torch.float32


def test_the_fused_kernel_and_the_plain_layers_give_the_same_result():
    """Without autograd a CPU bfloat16 SiLU network runs oneDNN's fused products; with it, plain ones."""
    weights = [torch.randn(1, 7, 32) / 3, torch.randn(1, 32, 32) / 6, torch.randn(1, 32, 4) / 6]
    biases = [torch.randn(1, 1, 32), torch.randn(1, 1, 32), torch.randn(1, 1, 4)]
    network = FrozenMLP(weights, biases, torch.nn.SiLU(), (5, 2), BFLOAT16)
    x, a = torch.randn(100, 5), torch.randn(100, 2)
    with torch.no_grad():
        fused = network(x, a)
    with torch.enable_grad():
        plain = network(x, a.requires_grad_(True)).detach()
    torch.testing.assert_close(fused, plain, rtol=0.02, atol=0.02)
    with pytest.raises(ValueError, match=r"input_sizes \[5, 3\] do not add up to the first layer's inputs \(7\)"):
        FrozenMLP(weights, biases, torch.nn.SiLU(), (5, 3))


def test_the_planning_copy_is_kept_until_the_weights_change():
    model, obs, action = fitted_model()
    first = model.planning_network(BFLOAT16)
    assert model.planning_network(BFLOAT16) is first
    assert model.planning_network(FLOAT32) is not first
    model.fit(obs, action, obs + 1.0, epochs=1, batch_size=256)
    refitted = model.planning_network(BFLOAT16)
    assert refitted is not first
    model.load_state_dict(model.state_dict())
    assert model.planning_network(BFLOAT16) is not refitted


def test_planning_dtype_names():
    assert resolve_planning_dtype("float32", "cpu") == FLOAT32
    assert resolve_planning_dtype("bfloat16", "cpu") == BFLOAT16
    assert resolve_planning_dtype("auto", "cpu") in (FLOAT32, CPU_AUTO, CPU_AUTO_AVX512_BF16)
    with pytest.raises(ValueError, match="planning_dtype must be one of 'auto', 'float32', 'bfloat16', got 'float16'"):
        resolve_planning_dtype("float16", "cpu")


@pytest.mark.parametrize("unit, auto", [("amx_bf16", CPU_AUTO), ("avx512_bf16", CPU_AUTO_AVX512_BF16), (None, FLOAT32)])
def test_auto_follows_the_cpus_bfloat16_unit_and_emulated_bfloat16_is_warned_about(monkeypatch, unit, auto):
    monkeypatch.setattr(frozen, "_cpu_bfloat16_unit", lambda: unit)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert resolve_planning_dtype("bfloat16", "cpu") == BFLOAT16
        assert resolve_planning_dtype("auto", "cpu") == auto
    messages = [str(warning.message) for warning in caught]
    assert len(messages) == (0 if unit else 1) and all("run slower than float32 here" in m for m in messages)
    # A compiled rollout fuses the casts: without AMX its autograd calls go bfloat16 from any batch.
    compiled = resolve_planning_dtype("auto", "cpu", compiled=True)
    assert compiled.min_rows_autograd == (0 if unit == "avx512_bf16" else auto.min_rows_autograd)
    assert (compiled.dtype, compiled.min_rows) == (auto.dtype, auto.min_rows)


@pytest.mark.parametrize(
    "vendor, flags, unit",
    [
        ("GenuineIntel", "avx2 avx512f amx_bf16 avx512_bf16", "amx_bf16"),
        ("AuthenticAMD", "avx2 avx512f avx512_bf16", "avx512_bf16"),
        ("GenuineIntel", "avx2 avx512f avx512_bf16 avx512_fp16", None),  # measured slower than float32 there
        ("AuthenticAMD", "avx2", None),
    ],
)
def test_bfloat16_counts_as_fast_with_amx_or_an_amd_cpus_avx512_bf16(monkeypatch, vendor, flags, unit):
    monkeypatch.setattr(frozen, "cpuinfo_field", {"vendor_id": vendor, "flags": flags}.get)
    frozen._cpu_bfloat16_unit.cache_clear()
    try:
        assert frozen._cpu_bfloat16_unit() == (unit if torch.backends.mkldnn.is_available() else None)
        assert frozen.bfloat16_is_fast("cpu") == (frozen._cpu_bfloat16_unit() is not None)
    finally:
        frozen._cpu_bfloat16_unit.cache_clear()


def test_auto_computes_small_batches_in_float32():
    """Below ``min_rows`` a bfloat16 network answers with its float32 copy, exactly the float32 network."""
    model, obs, action = fitted_model()
    auto, exact = model.planning_network(Precision(torch.bfloat16, min_rows=100)), model.planning_network(FLOAT32)
    with torch.no_grad():
        torch.testing.assert_close(auto(obs[:99], action[:99]), exact(obs[:99], action[:99]), rtol=0, atol=0)
        assert not torch.equal(auto(obs[:100], action[:100]), exact(obs[:100], action[:100]))


def test_auto_on_a_cuda_device_is_bfloat16_where_the_card_supports_it(monkeypatch):
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "is_bf16_supported", lambda *args, **kwargs: True)
    assert resolve_planning_dtype("auto", "cuda") == Precision(torch.bfloat16)
    monkeypatch.setattr(torch.cuda, "is_bf16_supported", lambda *args, **kwargs: False)
    assert resolve_planning_dtype("auto", "cuda:0") == FLOAT32
