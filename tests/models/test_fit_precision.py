"""fit_dtype: fits whose matrix products run in bfloat16 (autocast) learn what float32 fits learn,
the setting is checked, saved, and files from before it existed keep fitting in float32."""

import json
import zipfile

import pytest
import torch

from regmpc import RegularizedMPC
from regmpc.models.dae import DenoisingAutoencoder
from regmpc.models.dynamics import ProbabilisticDynamics
from regmpc.models.frozen import bfloat16_is_fast
from regmpc.models.training import fit_optimizer, fit_precision, resolve_fit_dtype
from tests.helpers import TINY_AGENT


def known_transitions(n: int = 1500) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    generator = torch.Generator().manual_seed(0)
    obs = torch.randn(n, 3, generator=generator)
    action = torch.rand(n, 1, generator=generator) * 2 - 1
    next_obs = obs + 0.1 * torch.stack([torch.sin(obs[:, 0]), obs[:, 1] * action[:, 0], torch.cos(obs[:, 2])], -1)
    return obs, action, next_obs


def test_names_resolve_and_bad_ones_are_refused():
    assert resolve_fit_dtype("float32", "cpu") == torch.float32
    assert resolve_fit_dtype("bfloat16", "cpu") == torch.bfloat16
    assert resolve_fit_dtype("auto", "cpu") == (torch.bfloat16 if bfloat16_is_fast("cpu") else torch.float32)
    with pytest.raises(ValueError, match="fit_dtype must be one of 'auto', 'float32', 'bfloat16', got 'float16'"):
        resolve_fit_dtype("float16", "cpu")
    with pytest.raises(ValueError, match="fit_dtype must be one of"):
        RegularizedMPC("Pendulum-v1", **TINY_AGENT, fit_dtype="half")
    with pytest.raises(ValueError, match="float32 or bfloat16"):
        fit_precision(torch.float16, "cpu")


def test_a_bfloat16_fit_computes_its_products_in_bfloat16_and_learns_as_float32_does():
    obs, action, next_obs = known_transitions()
    errors = {}
    for dtype in (torch.float32, torch.bfloat16):
        seen: list[torch.dtype] = []
        torch.manual_seed(0)
        model = ProbabilisticDynamics(3, 1, hidden_sizes=[64, 64], ensemble_size=2)
        hook = model.net.register_forward_hook(lambda _module, _args, out, seen=seen: seen.append(out.dtype))
        metrics = model.fit(obs, action, next_obs, epochs=30, generator=torch.Generator().manual_seed(0), matmul_dtype=dtype)
        hook.remove()
        assert all(p.dtype == torch.float32 for p in model.parameters())  # the weights stay float32
        errors[dtype] = metrics["val_mse"]
        assert seen[0] == dtype and seen[-1] == torch.float32  # the minibatches; the float32 validation last
    # Held-out error (normalised space, computed in float32 for both): about 1 untrained, 0.10 after these passes.
    assert errors[torch.float32] < 0.2
    assert errors[torch.bfloat16] == pytest.approx(errors[torch.float32], rel=0.1)


def test_a_bfloat16_dae_fit_removes_noise_as_a_float32_one_does():
    obs, action, _ = known_transitions()
    windows = torch.cat([obs, action], -1).unsqueeze(1)
    losses = {}
    for dtype in (torch.float32, torch.bfloat16):
        torch.manual_seed(0)
        dae = DenoisingAutoencoder(3, 1, hidden_sizes=[64, 64], noise_std=0.3)
        losses[dtype] = dae.fit(windows, epochs=20, matmul_dtype=dtype)["loss"]
    assert losses[torch.bfloat16] == pytest.approx(losses[torch.float32], rel=0.1)


def test_fit_dtype_is_saved_and_a_file_from_before_it_fits_in_float32(tmp_path):
    agent = RegularizedMPC("Pendulum-v1", **TINY_AGENT, fit_dtype="bfloat16")
    assert agent.policy.fit_dtype == torch.bfloat16
    agent.save(tmp_path / "agent.zip")
    assert RegularizedMPC.load(tmp_path / "agent.zip").fit_dtype == "bfloat16"
    with zipfile.ZipFile(tmp_path / "agent.zip") as archive:
        entries = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(entries["data"])
    del data["settings"]["fit_dtype"]  # what a file saved before the setting existed holds
    with zipfile.ZipFile(tmp_path / "older.zip", "w") as archive:
        for name, content in {**entries, "data": json.dumps(data).encode()}.items():
            archive.writestr(name, content)
    older = RegularizedMPC.load(tmp_path / "older.zip")
    assert older.fit_dtype == "float32" and older.policy.fit_dtype == torch.float32


def test_bfloat16_fits_take_the_fused_adam_step_and_float32_fits_the_unfused_one():
    weights = [torch.zeros(2, 2, requires_grad=True)]
    assert fit_optimizer(weights, 1e-3, torch.bfloat16, "cpu").defaults["fused"] is True
    assert not fit_optimizer(weights, 1e-3, torch.float32, "cpu").defaults["fused"]
    groups = [{"params": weights, "weight_decay": 1e-4}]
    assert fit_optimizer(groups, 1e-3, torch.bfloat16, "cpu").param_groups[0]["weight_decay"] == 1e-4
