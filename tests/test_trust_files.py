"""Saved files from someone else, second round (issue 45): an archive that names a module, files that
expand, and crafted or damaged archives and buffers; each case once failed on 0.5.4."""

import json
import sys
import uuid
import zipfile

import numpy as np
import pytest
import torch

from regmpc import PETS, RegularizedMPC
from regmpc.app.cli import main
from regmpc.common.archive import MAX_DATA_BYTES, SavedFileError
from tests.helpers import TINY_AGENT, short_pendulum


def entries(path):
    with zipfile.ZipFile(path) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


def rewrite(source, target, data=None, **replaced):
    """A copy of the archive ``source`` at ``target`` with ``data`` edited by the function ``data``
    and entries replaced by ``replaced`` (``policy_pth=...`` for policy.pth; None: left out)."""
    contents = entries(source)
    if data is not None:
        edited = json.loads(contents["data"])
        data(edited)
        contents["data"] = json.dumps(edited).encode()
    for name, content in replaced.items():
        contents[name.replace("_pth", ".pth")] = content
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, content in contents.items():
            if content is not None:
                archive.writestr(name, content)
    return target


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    folder = tmp_path_factory.mktemp("saved")
    RegularizedMPC("Pendulum-v1", **TINY_AGENT, seed=0).save(folder / "agent.zip")
    PETS("Pendulum-v1", **TINY_AGENT, seed=0).save(folder / "pets.zip")
    return folder


@pytest.fixture
def trap(tmp_path, monkeypatch):
    """A module that, when imported, leaves a marker file: (its name, the marker)."""
    name = f"regmpc_trap_{uuid.uuid4().hex}"
    marker = tmp_path / "imported"
    (tmp_path / f"{name}.py").write_text(f"open({str(marker)!r}, 'w').write('ran')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    yield name, marker
    sys.modules.pop(name, None)


# ----------------------------------------------------------------------------- 1: code runs on load
def named_module(trap_name):
    def edit(data):
        data["settings"]["policy"] = f"{trap_name}:Zen-v0"

    return edit


@pytest.mark.parametrize("cls, archive", [(RegularizedMPC, "agent.zip"), (PETS, "pets.zip")])
def test_a_setting_that_names_a_module_imports_nothing(cls, archive, saved, trap, tmp_path):
    name, marker = trap
    crafted = rewrite(saved / archive, tmp_path / "crafted.zip", named_module(name))
    with pytest.raises(SavedFileError, match=r"crafted.zip: .*settings hold 'policy', which this format does not define"):
        cls.load(crafted)
    assert not marker.exists()


def test_the_command_line_imports_nothing_from_such_an_archive(saved, trap, tmp_path, capsys):
    name, marker = trap
    crafted = rewrite(saved / "agent.zip", tmp_path / "crafted.zip", named_module(name))
    assert main(["evaluate", str(crafted), "--env", "Pendulum-v1", "--episodes", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(crafted) in err[0] and "'policy'" in err[0]
    assert not marker.exists()


def test_a_reward_reference_that_names_an_attribute_is_refused(saved, tmp_path):
    def edit(data):
        data["functions"]["reward_fn"] = {"registered": "Pendulum-v1", "part": "__class__"}

    with pytest.raises(SavedFileError, match="names no registered reward here"):
        RegularizedMPC.load(rewrite(saved / "agent.zip", tmp_path / "part.zip", edit))


# ----------------------------------------------------------------------------- 3: small files that expand
def test_a_data_entry_that_expands_is_refused_from_the_directory(saved, tmp_path):
    def pad(data):
        data["padding"] = " " * (MAX_DATA_BYTES + 1)

    bomb = rewrite(saved / "agent.zip", tmp_path / "bomb.zip", pad)
    assert bomb.stat().st_size < 200_000
    with pytest.raises(SavedFileError, match=r"bomb.zip: its 'data' entry would expand to \d+ bytes"):
        RegularizedMPC.load(bomb)


def test_weights_that_expand_past_what_the_settings_build_are_not_read(saved, tmp_path):
    bomb = rewrite(saved / "agent.zip", tmp_path / "bomb.zip", policy_pth=bytes(50 * 2**20))
    assert bomb.stat().st_size < 200_000
    with pytest.raises(SavedFileError, match=r"its 'policy.pth' would expand to 52428800 bytes; its settings' networks take"):
        RegularizedMPC.load(bomb)


def test_each_entry_is_read_once_and_only_the_weights_are_unpickled(saved, monkeypatch):
    opened = []
    original = zipfile.ZipFile.open

    def counting(self, name, *args, **kwargs):
        opened.append(name if isinstance(name, str) else name.filename)
        return original(self, name, *args, **kwargs)

    monkeypatch.setattr(zipfile.ZipFile, "open", counting)
    RegularizedMPC.load(saved / "agent.zip")
    assert sorted(opened) == ["data", "policy.pth"]


@pytest.mark.parametrize(
    "edit, message",
    [
        (
            lambda s: s["planner_kwargs"].update(population_size=20_000_000),
            r"population_size must be an integer in \[1, 100000\]",
        ),
        (lambda s: s["dynamics_kwargs"].update(hidden_sizes=[1_000_000]), r"hidden_sizes must be a list of layer widths"),
        (lambda s: s["dynamics_kwargs"].update(hidden_sizes=[8192] * 4), r"a network of \d+ parameters; at most 100000000"),
        (lambda s: s.update(horizon=10**6), r"horizon must be an integer in \[1, 1000\]"),
        (
            lambda s: s.update(n_particles=1000, planner_kwargs=dict(population_size=2000, n_elites=8)),
            r"2000 candidates x 1000 particles would put 2000000 rows through the model per planning step",
        ),
    ],
)
def test_settings_past_what_a_machine_holds_are_refused_before_anything_is_built(saved, tmp_path, edit, message):
    crafted = rewrite(saved / "agent.zip", tmp_path / "big.zip", lambda data: edit(data["settings"]))
    with pytest.raises(SavedFileError, match=message):
        RegularizedMPC.load(crafted)


def test_a_buffer_array_larger_than_its_shape_allows_is_not_read(tmp_path):
    agent = RegularizedMPC(short_pendulum(), **TINY_AGENT, seed=0)
    agent.learn(60)
    agent.save_replay_buffer(tmp_path / "buffer.npz")
    contents = entries(tmp_path / "buffer.npz")
    with zipfile.ZipFile(tmp_path / "expands.npz", "w", zipfile.ZIP_DEFLATED) as archive:
        for name, content in contents.items():
            if name == "observations.npy":
                with archive.open(name, "w") as handle:
                    np.save(handle, np.zeros((200_000, 1, 3)))
            else:
                archive.writestr(name, content)
    with pytest.raises(SavedFileError, match=r"expands.npz: its observations would expand to \d+ bytes; \d+ rows take"):
        agent.load_replay_buffer(tmp_path / "expands.npz")


# ----------------------------------------------------------------------------- 9: crafted or damaged files, one error
def truncated(path, target):
    target.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    return target


def deep_json(data):
    data["settings"]["planner_kwargs"] = json.loads("[" * 10 + "]" * 10)


CRAFTED_DATA = [
    (lambda d: d.__setitem__("settings", [1, 2]), "its settings is a JSON list"),
    (lambda d: d["settings"].update(horizon="5"), r"horizon must be an integer in \[1, 1000\], got '5'"),
    (lambda d: d["settings"].update(reg_weight="abc"), r"reg_weight must be a finite number >= 0, got 'abc'"),
    (lambda d: d["settings"].update(planner=["cem"]), r"planner must be a name"),
    (deep_json, r"planner_kwargs must be a dict"),
    (lambda d: d["progress"].update(num_timesteps=-1), r"progress num_timesteps must be an integer"),
    (lambda d: d["progress"].update(episode_history={"a": 1}), "episode_history must be a list of rows"),
    (lambda d: d["spaces"]["action"].update(dtype="object"), "a Box of dtype object"),
    (lambda d: d["spaces"]["action"].update(low=[[1, [2]]]), "a Box whose low is not an array of numbers"),
    (lambda d: d["spaces"].pop("observation"), "its spaces lack 'observation'"),
    (lambda d: d.update(n_envs=0), r"n_envs must be an integer in \[1, 1024\]"),
    (lambda d: d.update(train_freq=[0, "step"]), r"train_freq must be an integer"),
    (lambda d: d.update(train_freq="episode"), r"its train_freq 'episode' is not"),
    (lambda d: d.update(pickled=[["reward_fn"]]), "names entries this format does not pickle"),
    (lambda d: d["functions"].update(reward_fn={"registered": "Nothing-v0"}), "names no registered reward here"),
    (
        lambda d: d["settings"].update(action_noise={"NormalActionNoise": {"mean": [0], "sigma": "x"}}),
        "must be 1 finite numbers",
    ),
    (lambda d: d["settings"].update(replay_buffer_kwargs={"optimize_memory_usage": True}), "handle_timeout_termination"),
]


@pytest.mark.parametrize("edit, message", CRAFTED_DATA)
def test_a_crafted_archive_fails_with_one_error_that_names_the_file(saved, tmp_path, edit, message, capsys):
    crafted = rewrite(saved / "agent.zip", tmp_path / "crafted.zip", edit)
    with pytest.raises(SavedFileError, match=message) as raised:
        RegularizedMPC.load(crafted)
    assert str(raised.value).startswith(f"{crafted}: ")
    assert main(["evaluate", str(crafted), "--env", "Pendulum-v1", "--episodes", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"regmpc: error: {crafted}: "), err


@pytest.mark.parametrize(
    "policy_pth, message",
    [
        (b"garbage" * 10, r"its 'policy.pth' is not a file of weights \(\w+\)"),
        ("not tensors", r"its 'policy.pth' is not a dict of named tensors"),
    ],
)
def test_weights_that_are_not_weights_fail_without_advising_to_unpickle(saved, tmp_path, policy_pth, message):
    if isinstance(policy_pth, str):
        buffer = __import__("io").BytesIO()
        torch.save({"weights": [1, 2, 3]}, buffer)
        policy_pth = buffer.getvalue()
    crafted = rewrite(saved / "agent.zip", tmp_path / "weights.zip", policy_pth=policy_pth)
    with pytest.raises(SavedFileError, match=message) as raised:
        RegularizedMPC.load(crafted)
    assert "weights_only" not in str(raised.value)


def test_a_truncated_or_deeply_nested_archive_fails_with_the_same_error(saved, tmp_path):
    with pytest.raises(SavedFileError, match=r"truncated\.zip: not a saved RegularizedMPC agent"):
        RegularizedMPC.load(truncated(saved / "agent.zip", tmp_path / "truncated.zip"))
    nested = rewrite(saved / "agent.zip", tmp_path / "nested.zip")
    with zipfile.ZipFile(nested, "a") as archive:
        archive.writestr("data", b"[" * 100_000 + b"]" * 100_000)  # a second "data": the zip's directory names the last
    with pytest.raises(SavedFileError, match=r"nested\.zip: its .data. entry is not JSON"):
        RegularizedMPC.load(nested)


@pytest.fixture(scope="module")
def buffer_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("buffer")
    agent = RegularizedMPC(short_pendulum(), **TINY_AGENT, seed=0)
    agent.learn(60)
    agent.save_replay_buffer(folder / "buffer.npz")
    return folder / "buffer.npz"


def damaged_buffer(source, target, meta=None, drop=None, replace=None):
    contents = entries(source)
    with zipfile.ZipFile(target, "w") as archive:
        for name, content in contents.items():
            if name == drop:
                continue
            if name == "meta.npy" and meta is not None:
                with archive.open(name, "w") as handle:
                    np.save(handle, np.array(json.dumps(meta)))
            elif replace is not None and name == replace[0]:
                with archive.open(name, "w") as handle:
                    np.save(handle, replace[1], allow_pickle=True)
            else:
                archive.writestr(name, content)
    return target


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda src, dst: dst.write_bytes(b"") or dst, "not a readable zip file"),
        (lambda src, dst: damaged_buffer(src, dst, meta=[1, 2]), "its meta entry is not a regmpc replay buffer's"),
        (
            lambda src, dst: damaged_buffer(
                src, dst, meta={"format": "regmpc-replay-buffer-1", "buffer_size": 10, "n_envs": 1, "pos": 60, "full": False}
            ),
            r"pos must be an integer in \[0, 10\]",
        ),
        (lambda src, dst: damaged_buffer(src, dst, drop="rewards.npy"), "not a replay buffer saved by regmpc 0.2 or later"),
        (
            lambda src, dst: damaged_buffer(src, dst, replace=("rewards.npy", np.array([{"a": 1}] * 60, dtype=object))),
            "not a readable replay buffer",
        ),
    ],
)
def test_a_damaged_buffer_fails_with_one_error_that_names_the_file(buffer_file, tmp_path, make, message):
    agent = RegularizedMPC(short_pendulum(), **TINY_AGENT, seed=0)
    damaged = make(buffer_file, tmp_path / "damaged.npz")
    with pytest.raises(SavedFileError, match=message) as raised:
        agent.load_replay_buffer(damaged)
    assert str(raised.value).startswith(f"{damaged}: ")


def test_readme_states_the_bounds_a_saved_file_is_held_to():
    import pathlib

    from regmpc.common.checks import LIMITS, MAX_HIDDEN_WIDTH, MAX_PARAMETERS, MAX_PLANNING_ROWS

    readme = (pathlib.Path(__file__).parent.parent / "README.md").read_text()
    section = readme.split("## Saved files and trust")[1].split("\n## ")[0]
    for name, (low, high) in LIMITS.items():
        assert f"`{name}`" in section and f"{low} to {high}" in section, name
    for bound in (MAX_HIDDEN_WIDTH, MAX_PARAMETERS, MAX_PLANNING_ROWS, MAX_DATA_BYTES // 2**20):
        assert str(bound) in section
