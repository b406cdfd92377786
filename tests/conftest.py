import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering

import pytest
import torch


@pytest.fixture(autouse=True)
def _seeded_and_two_threads():
    torch.manual_seed(0)
    torch.set_num_threads(2)
    yield


@pytest.fixture(scope="session")
def campaign(tmp_path_factory):
    """The smoke grid, run once for the bench tests; tests that change it work on a copy."""
    from regmpc.app.cli import main
    from tests.helpers import SMOKE

    out = tmp_path_factory.mktemp("campaign")
    assert main(["bench", "run", str(SMOKE), "--out", str(out)]) == 0
    return out
