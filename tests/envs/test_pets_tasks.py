"""The PETS tasks: physics settings, rewards against the simulator's own positions, checkers, wheel."""

import subprocess
import sys
import zipfile

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import regmpc  # noqa: F401  (registers the environments)
from tests.helpers import build_and_unpack_wheel

TASKS = {
    # id: (obs dim, actions, episode steps, timestep, frame skip, control limit)
    "regmpc/CartpoleSwingup-v0": (5, 1, 200, 0.02, 2, 3.0),
    "regmpc/Reacher7DoF-v0": (17, 7, 150, 0.01, 2, 20.0),
    "regmpc/Pusher7DoF-v0": (20, 7, 150, 0.01, 4, 2.0),
    "regmpc/Pusher7DoF-v1": (20, 7, 150, 0.01, 4, 2.0),
}


@pytest.mark.parametrize("env_id", list(TASKS))
def test_spaces_physics_and_episode_length(env_id):
    obs_dim, n_actions, steps, timestep, skip, limit = TASKS[env_id]
    env = gym.make(env_id)
    plant = env.unwrapped
    assert env.observation_space.shape == (obs_dim,) and env.action_space.shape == (n_actions,)
    assert env.spec.max_episode_steps == steps
    assert plant.model.opt.timestep == timestep and plant.frame_skip == skip
    np.testing.assert_array_equal(env.action_space.high, np.full(n_actions, limit))
    if env_id != "regmpc/CartpoleSwingup-v0":
        np.testing.assert_array_equal(plant.model.opt.gravity, [0.0, 0.0, 0.0])
    else:
        assert plant.model.actuator_gear[0, 0] == 100.0
        length = np.linalg.norm(plant.model.site_pos[0])
        assert length == pytest.approx(0.6)
    env.reset(seed=0)
    for _ in range(steps - 1):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert not terminated and not truncated
    assert env.step(env.action_space.sample())[3]  # truncated at the episode length


def _simulator_reward(env_id, plant, action):
    if not env_id.startswith("regmpc/Pusher7DoF"):
        # After mj_step the stored positions belong to the last sub-step's start; recompute them
        # for the state the observation holds. (The pusher observes those stored positions, as
        # Gymnasium's and PETS's pushers do, so its check reads them as they are.)
        mujoco.mj_forward(plant.model, plant.data)
    if env_id == "regmpc/CartpoleSwingup-v0":
        tip = plant.data.site_xpos[0][[0, 2]]
        return np.exp(-np.sum((tip - np.array([0.0, 0.6])) ** 2) / 0.36) - 0.01 * np.sum(action**2)
    if env_id == "regmpc/Reacher7DoF-v0":
        end_effector = plant.data.site("end_effector").xpos
        goal = plant.data.body("goal").xpos
        return -np.sum((end_effector - goal) ** 2) - 0.01 * np.sum(action**2)
    obj, tip, goal = (plant.get_body_com(name) for name in ("object", "tips_arm", "goal"))
    return -1.25 * np.abs(obj - goal).sum() - 0.1 * np.sum(action**2) - 0.5 * np.abs(obj - tip).sum()


@pytest.mark.parametrize("env_id", list(TASKS))
def test_reward_matches_the_simulators_positions(env_id):
    env = gym.make(env_id)
    env.reset(seed=1)
    env.action_space.seed(1)
    for _ in range(40):
        action = env.action_space.sample().astype(np.float64)
        _, reward, _, _, _ = env.step(action)
        assert reward == pytest.approx(_simulator_reward(env_id, env.unwrapped, action), abs=1e-9)


def _object_pushed_from_an_overlap(env_id: str) -> float:
    """How far (m) the object moves in 0.2 s, torques off, from the first random arm pose whose palm
    overlaps it by more than 2 cm sideways."""
    env = gym.make(env_id)
    env.reset(seed=0)
    model, data = env.unwrapped.model, env.unwrapped.data
    object_body = model.body("object").id
    start, rng = data.qpos.copy(), np.random.default_rng(1)
    for _ in range(100_000):
        data.qpos[:] = start
        data.qpos[:7] = rng.uniform(model.jnt_range[:7, 0], model.jnt_range[:7, 1])
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        for contact in data.contact[: data.ncon]:
            bodies = {int(model.geom_bodyid[contact.geom1]), int(model.geom_bodyid[contact.geom2])}
            if object_body in bodies and 0 not in bodies and abs(contact.frame[2]) < 0.3 and contact.dist < -0.02:
                before = data.qpos[-4:-2].copy()
                mujoco.mj_step(model, data, nstep=20)
                return float(np.linalg.norm(data.qpos[-4:-2] - before))
    raise AssertionError("no pose with the palm inside the object")


def test_the_arm_pushes_the_object_on_v1_only():
    # v0's object (1.3e-8 kg) makes MuJoCo's mass-scaled contact all but forceless; v1's weighs 7.9e-6 kg.
    assert _object_pushed_from_an_overlap("regmpc/Pusher7DoF-v0") < 1e-4
    assert _object_pushed_from_an_overlap("regmpc/Pusher7DoF-v1") > 1e-3  # 3 mm measured, v0 5 micrometres
    v0, v1 = (gym.make(f"regmpc/Pusher7DoF-v{version}") for version in (0, 1))
    assert v1.reset(seed=3)[0].tolist() == v0.reset(seed=3)[0].tolist()  # the same task otherwise


def test_reacher_goal_is_drawn_per_episode_and_observed():
    env = gym.make("regmpc/Reacher7DoF-v0")
    first, _ = env.reset(seed=0)
    np.testing.assert_allclose(first[7:10], env.unwrapped.data.body("goal").xpos, atol=1e-12)
    second, _ = env.reset(seed=1)
    assert not np.allclose(first[7:10], second[7:10])
    assert np.abs(first[7:10] - [0.0, 0.25, 0.0]).max() < 0.5


@pytest.mark.parametrize("env_id", list(TASKS))
def test_checkers_reproducible_reset_and_bad_actions(env_id):
    env = gym.make(env_id)
    gym_check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(gym.make(env_id), warn=False)
    a, _ = env.reset(seed=5)
    b, _ = env.reset(seed=5)
    np.testing.assert_array_equal(a, b)
    action = np.full(env.action_space.shape, np.nan)
    with pytest.raises(ValueError, match=f"{env_id}.*non-finite"):
        env.step(action)
    twin = gym.make(env_id)
    env.reset(seed=2)
    twin.reset(seed=2)
    limit = env.action_space.high
    np.testing.assert_array_equal(env.step(limit * 5)[0], twin.step(limit)[0])  # clipped to the control range


@pytest.mark.parametrize("env_id", list(TASKS))
def test_headless_rendering(env_id):
    env = gym.make(env_id, render_mode="rgb_array", width=64, height=64)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (64, 64, 3) and frame.std() > 1


def test_models_ship_inside_the_wheel_of_the_package_version(tmp_path):
    from regmpc.version import __version__

    wheel, target = build_and_unpack_wheel(tmp_path)
    assert wheel.name.startswith(f"regmpc-{__version__}-")  # the metadata reads regmpc/version.py: one version
    names = zipfile.ZipFile(wheel).namelist()
    (metadata,) = [name for name in names if name.endswith(".dist-info/METADATA")]
    lines = zipfile.ZipFile(wheel).read(metadata).decode().splitlines()
    assert "License-Expression: MIT" in lines and "License-File: LICENSE" in lines  # PEP 639
    assert "Requires-Dist: cloudpickle" in lines  # imported by regmpc.common.archive
    assert any(line.startswith("Requires-Dist: pygame-ce") and "zoo" in line for line in lines)
    assert not any(line.startswith("Requires-Dist: pygame;") or line.startswith("Requires-Dist: pygame ") for line in lines)
    for asset in ("ant_gear30.xml", "cartpole_swingup.xml", "reacher7dof.xml", "pusher7dof.xml", "pusher7dof_v1.xml"):
        assert f"regmpc_envs/assets/{asset}" in names
    script = (
        "import sys; sys.path.insert(0, sys.argv[1]); import regmpc, regmpc_envs, gymnasium as gym;"
        "assert regmpc_envs.__file__.startswith(sys.argv[1]), regmpc_envs.__file__;"
        "[gym.make(i).reset(seed=0) for i in regmpc_envs.ENVIRONMENTS]; print('ok')"
    )
    result = subprocess.run([sys.executable, "-c", script, str(target)], capture_output=True, text=True, cwd=tmp_path)
    assert result.stdout.strip() == "ok", result.stderr
