"""Files a user saved and files from someone else: nothing saved is lost, nothing loaded runs code (issue 13)."""

import json
import zipfile

import numpy as np
import pytest
import torch

from regmpc import RegularizedMPC
from regmpc.app.cli import main
from tests.helpers import TINY_AGENT, short_pendulum, small_planner, tiny_networks


# ----------------------------------------------------------------------------- 3: interrupted buffer saves
def test_a_failed_replay_buffer_save_keeps_the_old_file_and_loading_checks_shapes(tmp_path, monkeypatch):
    agent = RegularizedMPC(short_pendulum(), **TINY_AGENT, seed=0)
    agent.learn(60)
    path = tmp_path / "buffer.npz"
    agent.save_replay_buffer(path)
    before = path.read_bytes()

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", broken)
    with pytest.raises(OSError, match="disk full"):
        agent.save_replay_buffer(path)
    monkeypatch.undo()
    assert path.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["buffer.npz"]
    other = RegularizedMPC("MountainCarContinuous-v0", **TINY_AGENT, reward_fn=lambda o, a, n: -(n**2).sum(-1))
    with pytest.raises(ValueError, match="observations has shape"):
        other.load_replay_buffer(path)


def test_a_pickled_buffer_is_refused_unless_trusted(tmp_path):
    agent = RegularizedMPC(short_pendulum(), **TINY_AGENT, seed=0)
    agent.learn(60)
    from stable_baselines3.common.save_util import save_to_pkl

    save_to_pkl(tmp_path / "old.pkl", agent.replay_buffer)
    with pytest.raises(ValueError, match="trusted=True"):
        agent.load_replay_buffer(tmp_path / "old.pkl")
    size = agent.replay_buffer.size()
    agent.load_replay_buffer(tmp_path / "old.pkl", trusted=True)
    assert agent.replay_buffer.size() == size


# ----------------------------------------------------------------------------- 1: loading runs no code
class TouchOnUnpickle:
    """A pickle payload: unpickling it creates ``path`` (standing for any code an attacker wants run)."""

    def __init__(self, path) -> None:
        self.path = path

    def __reduce__(self):
        import pathlib

        return (pathlib.Path.touch, (pathlib.Path(self.path),))


def crafted_archives(tmp_path, marker):
    import base64
    import pickle

    agent = RegularizedMPC("Pendulum-v1", **TINY_AGENT)
    agent.save(tmp_path / "good.zip")
    with zipfile.ZipFile(tmp_path / "good.zip") as good:
        entries = {name: good.read(name) for name in good.namelist()}
    payload = pickle.dumps(TouchOnUnpickle(marker))
    with zipfile.ZipFile(tmp_path / "pickled_entry.zip", "w") as archive:  # today's format, one entry pickled
        data = json.loads(entries["data"])
        data["functions"]["reward_fn"], data["pickled"] = None, ["reward_fn"]
        for name, content in {**entries, "data": json.dumps(data).encode(), "pickled/reward_fn": payload}.items():
            archive.writestr(name, content)
    with zipfile.ZipFile(tmp_path / "sb3_style.zip", "w") as archive:  # 0.1's format, a forged marker and algorithm
        forged = {
            "algorithm": "RegularizedMPC",
            "regmpc_version": "0.1.0",
            "reward_fn": {":serialized:": base64.b64encode(payload).decode()},
        }
        archive.writestr("data", json.dumps(forged))
        archive.writestr("policy.pth", entries["policy.pth"])
    (tmp_path / "buffer.pkl").write_bytes(payload)


def test_loading_a_crafted_file_runs_none_of_its_code(tmp_path):
    marker = tmp_path / "pwned"
    crafted_archives(tmp_path, marker)
    for name in ("pickled_entry.zip", "sb3_style.zip"):
        with pytest.raises(ValueError, match="trusted=True"):
            RegularizedMPC.load(tmp_path / name)
        assert main(["evaluate", str(tmp_path / name), "--env", "Pendulum-v1", "--episodes", "1"]) == 2
    agent = RegularizedMPC("Pendulum-v1", **TINY_AGENT)
    with pytest.raises(ValueError, match="trusted=True"):
        agent.load_replay_buffer(tmp_path / "buffer.pkl")
    assert not marker.exists()
    # The opt-in does what it says (and so is only for files from a trusted source).
    with pytest.raises(Exception):  # noqa: B017  the payload is not a reward function: what matters is it ran
        RegularizedMPC.load(tmp_path / "pickled_entry.zip", trusted=True).predict(np.zeros(3, dtype=np.float32))
    assert marker.exists()


def test_a_saved_agent_is_plain_data_and_tensors():
    agent = RegularizedMPC("Pendulum-v1", **{**TINY_AGENT, "planner": "icem", "planner_kwargs": small_planner("icem")}, seed=3)
    import pathlib
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "agent.zip"
        agent.save(path)
        with zipfile.ZipFile(path) as archive:
            assert sorted(archive.namelist()) == ["data", "policy.pth"]
            data = json.loads(archive.read("data"))
        assert data["functions"]["reward_fn"] == {"registered": "Pendulum-v1"} and data["pickled"] == []
        loaded = RegularizedMPC.load(path)  # no env, no trust needed
    assert loaded.policy.settings == agent.policy.settings
    obs = np.array([0.3, -0.9, 1.5], dtype=np.float32)
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], agent.predict(obs, deterministic=True)[0])


def test_a_dae_agent_loads_to_plan_without_its_regulariser(tmp_path):
    agent = RegularizedMPC("Pendulum-v1", **TINY_AGENT, seed=3)
    agent.save(tmp_path / "agent.zip")
    plain = RegularizedMPC.load(tmp_path / "agent.zip", regularizer="none")
    assert agent.policy.regularizer is not None and plain.policy.regularizer is None
    plain_weights, saved_weights = plain.policy.dynamics.state_dict(), agent.policy.dynamics.state_dict()
    assert all(torch.equal(plain_weights[name], saved_weights[name]) for name in saved_weights)
    assert plain.predict(np.zeros(3, dtype=np.float32), deterministic=True)[0].shape == (1,)
    with pytest.raises(ValueError, match=r"do not fit the settings given to load \(dynamics_kwargs\)"):
        RegularizedMPC.load(tmp_path / "agent.zip", dynamics_kwargs=dict(hidden_sizes=[8]))
    narrow = RegularizedMPC("Pendulum-v1", **{**TINY_AGENT, **tiny_networks([8])}, seed=3)
    narrow.save(tmp_path / "narrow.zip")
    with zipfile.ZipFile(tmp_path / "narrow.zip") as source, zipfile.ZipFile(tmp_path / "agent.zip") as target:
        entries = {name: target.read(name) for name in target.namelist()}
        entries["policy.pth"] = source.read("policy.pth")  # another agent's networks under this one's settings
    with zipfile.ZipFile(tmp_path / "mismatched.zip", "w") as archive:
        for name, content in entries.items():
            archive.writestr(name, content)
    with pytest.raises(ValueError, match="do not fit the settings saved with them"):
        RegularizedMPC.load(tmp_path / "mismatched.zip")


# ----------------------------------------------------------------------------- 3: SIGKILL while saving
SAVER = """
import sys, gymnasium as gym, torch
from stable_baselines3.common.monitor import Monitor
from regmpc import RegularizedMPC
torch.set_num_threads(1)
settings = dict(horizon=4, planner_kwargs=dict(population_size=16, n_elites=4), model_epochs=1,
                dynamics_kwargs=dict(hidden_sizes=[64, 64]), regularizer_kwargs=dict(hidden_sizes=[64, 64]))
agent = RegularizedMPC(Monitor(gym.make("Pendulum-v1", max_episode_steps=50)), **settings, seed=0)
agent.learn(int(sys.argv[3]))
while True:
    agent.save(sys.argv[1])
    agent.save_replay_buffer(sys.argv[2])
    print("saved", flush=True)
"""


def test_killing_a_process_while_it_saves_never_loses_the_previous_files(tmp_path):
    import random
    import signal
    import subprocess
    import sys
    import time

    agent_path, buffer_path = tmp_path / "agent.zip", tmp_path / "buffer.npz"
    rng = random.Random(0)
    for attempt in range(4):
        steps = 50 * (attempt + 1)  # each run's files differ from the last
        child = subprocess.Popen(
            [sys.executable, "-c", SAVER, str(agent_path), str(buffer_path), str(steps)], stdout=subprocess.PIPE, text=True
        )
        assert child.stdout is not None and child.stdout.readline().strip() == "saved"
        time.sleep(rng.uniform(0.0, 0.15))  # somewhere inside a later save, most likely
        child.send_signal(signal.SIGKILL)
        child.wait()
        loaded = RegularizedMPC.load(agent_path, env=short_pendulum())
        loaded.load_replay_buffer(buffer_path)
        assert loaded.replay_buffer.size() == steps


def test_a_saved_environment_reference_cannot_import_a_module(tmp_path, monkeypatch):
    # Gymnasium imports the module named in a "module:EnvId" id; a file must not be able to choose one.
    marker = tmp_path / "imported"
    (tmp_path / "planted.py").write_text(f"import pathlib\npathlib.Path({str(marker)!r}).touch()\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    agent = RegularizedMPC("regmpc/CartpoleSwingup-v0", **TINY_AGENT)
    agent.save(tmp_path / "good.zip")
    with zipfile.ZipFile(tmp_path / "good.zip") as good:
        entries = {name: good.read(name) for name in good.namelist()}
    data = json.loads(entries["data"])
    assert data["functions"]["reward_fn"]["env"] == "regmpc/CartpoleSwingup-v0"
    data["functions"]["reward_fn"]["env"] = "planted:regmpc/CartpoleSwingup-v0"
    with zipfile.ZipFile(tmp_path / "planted.zip", "w") as archive:
        for name, content in {**entries, "data": json.dumps(data).encode()}.items():
            archive.writestr(name, content)
    with pytest.raises(ValueError, match="not registered here"):
        RegularizedMPC.load(tmp_path / "planted.zip")
    assert not marker.exists()
    assert RegularizedMPC.load(tmp_path / "good.zip").reward_fn is not None  # the honest reference still resolves


def test_load_prints_the_system_info_of_today_and_of_the_save(tmp_path, capsys):
    RegularizedMPC("Pendulum-v1", **TINY_AGENT).save(tmp_path / "agent.zip")
    capsys.readouterr()
    RegularizedMPC.load(tmp_path / "agent.zip", print_system_info=True)
    said = capsys.readouterr().out
    current, saved = said.split("== SAVED MODEL SYSTEM INFO ==")
    assert "== CURRENT SYSTEM INFO ==" in current and "PyTorch" in current
    assert f"- PyTorch: {torch.__version__}" in saved and "- Stable-Baselines3:" in saved


def test_every_constructor_keyword_is_saved_or_exempt_with_a_reason(tmp_path):
    import inspect

    from regmpc.regmpc.archive_format import NOT_SETTINGS, SETTINGS

    keywords = set(inspect.signature(RegularizedMPC.__init__).parameters) - {"self"}
    assert keywords == set(SETTINGS) | set(NOT_SETTINGS), keywords ^ (set(SETTINGS) | set(NOT_SETTINGS))
    assert all(reason for reason in NOT_SETTINGS.values())
    RegularizedMPC("Pendulum-v1", **TINY_AGENT, stats_window_size=7, tensorboard_log=str(tmp_path / "tb")).save(tmp_path / "a")
    loaded = RegularizedMPC.load(tmp_path / "a.zip")
    assert loaded._stats_window_size == 7 and loaded.tensorboard_log is None
    assert RegularizedMPC.load(tmp_path / "a.zip", tensorboard_log="tb").tensorboard_log == "tb"
