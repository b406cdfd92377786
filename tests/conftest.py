import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering

import pytest
import torch


@pytest.fixture(autouse=True)
def _seeded_and_two_threads():
    torch.manual_seed(0)
    torch.set_num_threads(2)
    yield
