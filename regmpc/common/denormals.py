"""Flushing subnormal floats to zero in torch's CPU threads while a model fits or plans.

A float32 below 1.2e-38 is subnormal, and x86 CPUs handle subnormal operands in microcode: a
500 x 200 x 200 float32 product with subnormal inputs took 134 times as long on the project's
machine (benchmarks/LOG.md). SiLU networks make them (SiLU(x) = x * sigmoid(x) is subnormal for x
from about -108 to -92, its derivative from about -87 down), and on regmpc/AntGear30-v5 their
share in the products grew a hundredfold or more per episode (benchmarks/probes/ant_subnormals.py). The x86 flags FTZ and DAZ
turn them into zeros, a change no controller can see; but the flags belong to each thread, and
``torch.set_flush_denormal`` sets only the calling one, so :func:`flush_denormals` also sets them
on every thread of torch's OpenMP pool and puts every thread's flags back afterwards.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import pathlib
import threading
from collections.abc import Callable, Iterator

import torch

_HALF_TINY = torch.finfo(torch.float32).tiny / 2
_OPENMP_LIBRARIES = ("libgomp", "libiomp5", "libomp")  # all three export GNU's GOMP_parallel


def flushing_on_this_thread() -> bool:
    """Whether this thread flushes subnormal floats to zero (a subnormal result comes out as 0)."""
    return float(torch.tensor(_HALF_TINY, dtype=torch.float64).float().mul(1.0)) == 0.0


@functools.cache
def _openmp_parallel() -> Callable[[Callable[[], None]], None] | None:
    """Runs a function once on every thread of the OpenMP pool torch computes with, or None where
    that pool cannot be found (no OpenMP, or not Linux): then only the calling thread is set."""
    if "OpenMP" not in torch.__config__.parallel_info():
        return None
    try:
        maps = pathlib.Path("/proc/self/maps").read_text()
    except OSError:
        return None
    mapped = (line[line.index("/") :] for line in maps.splitlines() if "/" in line)  # a path may hold spaces
    paths = {path for path in mapped if any(name in path.rsplit("/", 1)[-1] for name in _OPENMP_LIBRARIES)}
    for path in sorted(paths):
        try:
            library = ctypes.CDLL(path)  # the copy already loaded: the pool is the one torch uses
            parallel = library.GOMP_parallel
        except (OSError, AttributeError):
            continue
        parallel.restype = None
        parallel.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint, ctypes.c_uint]
        callback_type = ctypes.CFUNCTYPE(None, ctypes.c_void_p)

        def on_every_thread(function: Callable[[], None], _parallel=parallel, _callback_type=callback_type) -> None:
            callback = _callback_type(lambda _data: function())
            _parallel(ctypes.cast(callback, ctypes.c_void_p), None, torch.get_num_threads(), 0)

        return on_every_thread
    return None


def _run_on_torch_threads(function: Callable[[], None]) -> None:
    on_every_thread = _openmp_parallel()
    if on_every_thread is None or torch.get_num_threads() == 1:
        function()
    else:
        on_every_thread(function)  # the calling thread is one of the team


class _Scopes:
    """How many :func:`flush_denormals` blocks are open in this process: only the outermost sets
    and restores the threads' flags (setting them costs a pass over the pool, ~0.4 ms on 2 threads)."""

    def __init__(self) -> None:
        self.lock, self.open = threading.Lock(), 0

    def enter(self) -> bool:
        with self.lock:
            self.open += 1
            return self.open == 1

    def leave(self) -> bool:
        with self.lock:
            self.open -= 1
            return self.open == 0


_SCOPES = _Scopes()


@contextlib.contextmanager
def flush_denormals() -> Iterator[None]:
    """Inside, torch's CPU threads flush subnormal floats to zero (FTZ and DAZ); on leaving the
    outermost such block, each thread gets back the setting it had. Does nothing on a CPU without
    the flags; where torch's OpenMP pool cannot be reached, only the calling thread is set."""
    before: dict[int, bool] = {}
    lock = threading.Lock()

    def turn_on() -> None:
        was_on = flushing_on_this_thread()
        with lock:
            before[threading.get_ident()] = was_on
        if not was_on:
            torch.set_flush_denormal(True)

    def put_back() -> None:
        if not before.get(threading.get_ident(), False):
            torch.set_flush_denormal(False)

    outermost = _SCOPES.enter()
    try:
        if outermost:
            _run_on_torch_threads(turn_on)
        yield
    finally:
        if _SCOPES.leave():
            _run_on_torch_threads(put_back)
