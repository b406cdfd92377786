"""Frozen copies of a network's weights for planning rollouts, in float32 or bfloat16.

Planning evaluates the same small MLP tens of thousands of times per step with fixed weights, so
the weights are prepared once (folded, cast, and for bfloat16 on a CPU pre-packed for oneDNN) and
the hidden layers run in the planning dtype. The output layer always runs in float32: what comes
out (a state change, a denoised window) is added to or compared with float32 values, and bfloat16's
8-bit mantissa would cost more precision there than the layer costs time.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import torch
from torch import nn

from regmpc.common.cpu import cpuinfo_field

PLANNING_DTYPES = ("auto", "float32", "bfloat16")


@functools.cache
def _cpu_bfloat16_unit() -> str | None:
    """Which of this CPU's units multiplies bfloat16 matrices faster than float32 ("amx_bf16" before
    "avx512_bf16"; Linux flags), None when it has neither (or torch has no oneDNN).

    AVX512-BF16 counts on AMD CPUs only: on AMD EPYCs its products ran 2.0x float32's, on an Intel Xeon
    without AMX (a 5th-generation Xeon whose hypervisor hides AMX) oneDNN's AVX512-BF16 kernels ran at
    0.26-0.58x float32's at every size the planners and fits use (benchmarks/LOG.md, "bfloat16 on an Intel
    Xeon without AMX").
    """
    flags = (cpuinfo_field("flags") or "").split()
    if not torch.backends.mkldnn.is_available():
        return None
    if "amx_bf16" in flags:
        return "amx_bf16"
    if "avx512_bf16" in flags and cpuinfo_field("vendor_id") == "AuthenticAMD":
        return "avx512_bf16"
    return None


@dataclass(frozen=True)
class Precision:
    """What a planning network's hidden layers compute in.

    :param dtype: float32 or bfloat16.
    :param min_rows: a call with fewer rows than this (without autograd) runs in float32 instead.
    :param min_rows_autograd: the same for a call that autograd records (gradient-based planners).
    """

    dtype: torch.dtype = torch.float32
    min_rows: int = 0
    min_rows_autograd: int = 0

    def uses_bfloat16(self, rows: int) -> bool:
        needed = self.min_rows_autograd if torch.is_grad_enabled() else self.min_rows
        return self.dtype == torch.bfloat16 and rows >= needed


FLOAT32 = Precision()
# On the project's 2-core AMX machine bfloat16 was slower than float32 below about these batch
# sizes (one SiLU network of 3 x 200, benchmarks/planning_speed.py and benchmarks/LOG.md): a CEM
# population of 500 gains, Adam's handful of restarts would lose, so "auto" keeps them float32.
CPU_AUTO = Precision(torch.bfloat16, min_rows=384, min_rows_autograd=1024)
# Without AMX, AVX512-BF16's products gain from far smaller batches (an AMD EPYC, one thread: a DAE of
# 3 x 200 takes 0.44 ms against 0.55 in float32 at 90 rows with its gradient, 0.92 against 1.84 at 375;
# benchmarks/LOG.md, "bfloat16 below AMX's thresholds"): the DAE's windows of Adam's few restarts gain
# too, an ensemble member's handful of rows stays float32.
CPU_AUTO_AVX512_BF16 = Precision(torch.bfloat16, min_rows=64, min_rows_autograd=96)


def check_dtype_name(setting: str, name: str) -> None:
    """:raises ValueError: ``name``, the value of ``setting`` (planning_dtype, fit_dtype), is not one of
    :data:`PLANNING_DTYPES`."""
    if name not in PLANNING_DTYPES:
        raise ValueError(f"{setting} must be one of {', '.join(map(repr, PLANNING_DTYPES))}, got {name!r}.")


def resolve_planning_dtype(name: str, device: torch.device | str, compiled: bool = False) -> Precision:
    """The precision planning rollouts run in: ``"auto"`` is bfloat16 on a CPU with AMX or
    an AMD CPU's AVX512-BF16 (for batches large enough to gain, :data:`CPU_AUTO` with AMX, :data:`CPU_AUTO_AVX512_BF16`
    without) and on a CUDA device with bfloat16 support, float32 elsewhere; ``"bfloat16"`` is bfloat16
    for every batch. ``compiled``: the rollouts autograd records are compiled (``planning_compile``), which
    fuses the casts into the kernels around the products, so without AMX those go bfloat16 from any batch
    (an ensemble member's 5 rows included: benchmarks/LOG.md, "Compiled planning").

    :raises ValueError: ``name`` is not one of :data:`PLANNING_DTYPES`.
    """
    check_dtype_name("planning_dtype", name)
    device = torch.device(device)
    if name == "bfloat16" and device.type == "cpu" and _cpu_bfloat16_unit() is None:
        # oneDNN emulates bfloat16 products without AMX or AVX512-BF16: 2.9 against 54 GFLOPS in
        # float32 on an AVX2 AMD EPYC (benchmarks/LOG.md, "Planning in bfloat16"); an Intel CPU's
        # AVX512-BF16 without AMX ran at 0.26-0.58x float32's.
        warnings.warn(
            "planning_dtype='bfloat16' on a CPU without AMX, and without an AMD CPU's AVX512-BF16: bfloat16 "
            "matrix products run slower than float32 here (emulated without AVX512-BF16, 0.3-0.6x float32's "
            "with an Intel CPU's); planning_dtype='auto' plans in float32 on it.",
            UserWarning,
            stacklevel=2,
        )
    if name != "auto":
        return Precision(getattr(torch, name))
    if not bfloat16_is_fast(device):
        return FLOAT32
    if device.type != "cpu":
        return Precision(torch.bfloat16)
    if _cpu_bfloat16_unit() != "avx512_bf16":
        return CPU_AUTO
    return dataclasses.replace(CPU_AUTO_AVX512_BF16, min_rows_autograd=0) if compiled else CPU_AUTO_AVX512_BF16


def bfloat16_is_fast(device: torch.device | str) -> bool:
    """Whether ``device`` multiplies bfloat16 matrices in hardware faster than float32: a CPU with AMX or an AMD CPU's
    AVX512-BF16, a CUDA device that supports bfloat16 (what ``"auto"`` dtypes choose bfloat16 on)."""
    device = torch.device(device)
    if device.type == "cuda":
        return torch.cuda.is_available() and torch.cuda.is_bf16_supported()
    return device.type == "cpu" and _cpu_bfloat16_unit() is not None


def weights_version(module: nn.Module) -> tuple[tuple[int, int], ...]:
    """Changes whenever a parameter or buffer of ``module`` is replaced or modified in place (an
    optimiser step, ``load_state_dict``, a normaliser fit): the key of a cached planning copy."""
    return tuple((id(t), t._version) for t in itertools.chain(module.parameters(), module.buffers()))


class PlanningCache:
    """One planning copy of a module's weights, rebuilt only when they change (see :func:`weights_version`)."""

    def __init__(self) -> None:
        self._key: tuple | None = None
        self._copy: Any = None

    def get(self, module: nn.Module, build: Callable[[], Any], *settings: Any) -> Any:
        """``build()``'s copy for ``module``'s current weights and these ``settings`` (e.g. the dtype)."""
        key = (settings, weights_version(module))
        if key != self._key:
            self._copy, self._key = build(), key
        return self._copy


class FrozenMLP:
    """An MLP with fixed weights: ``activation`` after every layer but the last.

    :param weights: per layer (E, in, out), E members evaluated as a batch (E = 1: plain 2-D products).
    :param biases: per layer (E, 1, out).
    :param input_sizes: the first layer's input in parts (e.g. observation and action sizes), so a
        caller passes them separately and nothing is concatenated in float32.
    :param precision: the hidden layers' dtype (inputs are cast to it; the output is float32) and
        the batch sizes below which a bfloat16 network computes in float32.
    """

    def __init__(
        self,
        weights: Sequence[torch.Tensor],
        biases: Sequence[torch.Tensor],
        activation: nn.Module,
        input_sizes: Sequence[int],
        precision: Precision = FLOAT32,
    ) -> None:
        if sum(input_sizes) != weights[0].shape[1]:
            raise ValueError(
                f"input_sizes {list(input_sizes)} do not add up to the first layer's inputs ({weights[0].shape[1]})."
            )
        self.members = weights[0].shape[0]
        self.precision, self.activation = precision, activation
        dtype = self.dtype = precision.dtype
        small_batches = dtype != torch.float32 and (precision.min_rows or precision.min_rows_autograd)
        self.float32 = FrozenMLP(weights, biases, activation, input_sizes) if small_batches else None
        self.single = self.members == 1
        weights = [w.detach()[0] if self.single else w.detach() for w in weights]
        biases = [b.detach()[0] if self.single else b.detach() for b in biases]
        # float32's first layer reads the parts without concatenating them; bfloat16 products with
        # a handful of input columns are slow, so there the parts are joined (once cast) instead.
        self.first_parts = list(torch.split(weights[0], list(input_sizes), dim=-2)) if dtype == torch.float32 else None
        self.hidden = [(w.to(dtype), b.to(dtype)) for w, b in zip(weights[:-1], biases[:-1])]
        self.last = weights[-1].float(), biases[-1].float()
        self.packed = self._pack(weights, biases) if self._packs() else None

    def _packs(self) -> bool:
        return (
            self.single
            and self.dtype == torch.bfloat16
            and self.last[0].device.type == "cpu"
            and isinstance(self.activation, nn.SiLU)
            and hasattr(torch.ops.mkldnn, "_linear_pointwise")
        )

    def _pack(self, weights: Sequence[torch.Tensor], biases: Sequence[torch.Tensor]) -> list | None:
        """oneDNN's pre-packed (out, in) weights, each layer's SiLU fused into its product; None
        when this build of PyTorch lacks the kernel."""
        try:
            return [
                (torch.ops.mkldnn._reorder_linear_weight(w.t().contiguous().to(self.dtype)), b.reshape(-1).to(self.dtype))
                for w, b in zip(weights[:-1], biases[:-1])
            ]
        except (RuntimeError, AttributeError):
            return None

    def __call__(self, *inputs: torch.Tensor) -> torch.Tensor:
        """:param inputs: the first layer's parts, each (N, d_i), or (E, N, d_i) for E members
            (a 2-D input to several members is shared by all).
        :return: (N, out) for a single network, else (E, N, out), float32.
        """
        if self.float32 is not None and not self.precision.uses_bfloat16(inputs[0].shape[-2]):
            return self.float32(*inputs)
        if not self.single:
            inputs = tuple(x.expand(self.members, -1, -1) if x.dim() == 2 else x for x in inputs)
        if self.first_parts is not None:
            (weight, bias), rest = self.hidden[0], self.hidden[1:]
            hidden = self._product(bias, inputs[0], self.first_parts[0])
            for x, part in zip(inputs[1:], self.first_parts[1:]):
                hidden = hidden.addmm_(x, part) if self.single else hidden.baddbmm_(x, part)
            hidden = self.activation(hidden)
        else:
            hidden, rest = torch.cat([x.to(self.dtype) for x in inputs], -1), self.hidden
            if self.packed is not None and not torch.is_grad_enabled():
                for packed_weight, packed_bias in self.packed:
                    hidden = torch.ops.mkldnn._linear_pointwise(hidden, packed_weight, packed_bias, "swish", [], "")
                rest = []
        for weight, bias in rest:
            hidden = self.activation(self._product(bias, hidden, weight))
        return self._product(self.last[1], hidden.float(), self.last[0])

    def _product(self, bias: torch.Tensor, x: torch.Tensor, weight: torch.Tensor) -> torch.Tensor:
        # addmm adds the bias inside the product: one pass over the output instead of two.
        return torch.addmm(bias, x, weight) if self.single else torch.baddbmm(bias, x, weight)
