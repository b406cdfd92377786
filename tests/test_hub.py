"""Sharing on the Hugging Face Hub without a network: a repository packaged into a local folder in
the Hub's (the Zoo's) layout, with its model card, loads back from that folder."""

import json

import numpy as np
import pytest

from regmpc import RegularizedMPC
from regmpc.app.cli import main
from regmpc.app.hub import load_from_hub, package
from regmpc.common.archive import SavedFileError
from tests.helpers import TINY_AGENT, small_planner


@pytest.fixture
def saved(tmp_path):
    agent = RegularizedMPC("Pendulum-v1", **{**TINY_AGENT, "planner": "adam", "planner_kwargs": small_planner("adam")}, seed=0)
    agent.save(tmp_path / "agent.zip")
    return agent, tmp_path / "agent.zip"


def test_a_packaged_repository_has_the_zoo_layout_and_a_card_that_says_how_to_load_it(saved, tmp_path):
    _, path = saved
    results = {"mean": -150.5, "std": 12.25, "returns": [-140.0, -161.0]}
    folder = package(path, "Pendulum-v1", "you/regmpc_adam-Pendulum-v1", tmp_path / "repo", results)
    assert sorted(p.name for p in folder.iterdir()) == ["README.md", "regmpc_adam-Pendulum-v1.zip", "results.json"]
    card = (folder / "README.md").read_text()
    assert card.startswith("---\nlibrary_name: regmpc\n") and "- Pendulum-v1" in card
    assert "value: -150.50 +/- 12.25" in card and "regmpc hub load you/regmpc_adam-Pendulum-v1" in card
    assert json.loads((folder / "results.json").read_text())["mean"] == -150.5


def test_an_agent_loads_back_from_the_folder_and_plans_the_same(saved, tmp_path):
    agent, path = saved
    folder = package(path, "Pendulum-v1", "you/repo", tmp_path / "repo")
    loaded = load_from_hub(folder)
    obs = np.array([0.6, 0.8, -0.5], dtype=np.float32)
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], agent.predict(obs, deterministic=True)[0])


def test_the_command_line_pushes_locally_and_loads(saved, tmp_path, capsys):
    _, path = saved
    folder, output = tmp_path / "repo", tmp_path / "fetched.zip"
    push = ["hub", "push", str(path), "--env", "Pendulum-v1", "--repo-id", "you/repo", "--folder", str(folder), "--local-only"]
    assert main(push) == 0
    assert main(["hub", "load", str(folder), "-o", str(output)]) == 0
    assert isinstance(RegularizedMPC.load(output), RegularizedMPC) and "loads without trust" in capsys.readouterr().out


def test_only_regmpc_agents_are_packaged_and_a_repository_holds_one(tmp_path, saved):
    from stable_baselines3 import SAC

    SAC("MlpPolicy", "Pendulum-v1", buffer_size=100).save(tmp_path / "sac.zip")
    with pytest.raises(SavedFileError, match="regmpc hub shares regmpc's own agents"):
        package(tmp_path / "sac.zip", "Pendulum-v1", "you/sac", tmp_path / "repo")
    (tmp_path / "two").mkdir()
    for name in ("a.zip", "b.zip"):
        (tmp_path / "two" / name).write_bytes(saved[1].read_bytes())
    with pytest.raises(FileNotFoundError, match="holds 2 agent zips"):
        load_from_hub(tmp_path / "two")
