"""The two-phase reactor against the checks of Ricker's code (shared/reference/reactor.md)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from regmpc_envs import reactor_plant as plant
from regmpc_envs.reactor_data import collect_pi_data
from regmpc_envs.reactor_pi import MultiloopPI
from regmpc_envs.two_phase_reactor import SCENARIOS, TwoPhaseReactorEnv
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

import regmpc  # noqa: F401  (registers the environments)

ENV_ID = "regmpc/TwoPhaseReactor-v0"


def run_pi(scenario: str, hours: float = 30.0):
    env = TwoPhaseReactorEnv(scenario)
    controller = MultiloopPI(env=env)
    obs, info = env.reset(seed=0)
    observations, actions, states, state = [obs], [], [info["state"]], None
    for _ in range(round(hours / 0.1)):
        action, state = controller.predict(obs, state)
        obs, _, terminated, _, info = env.step(action)
        observations.append(obs)
        actions.append(action)
        states.append(info["state"])
        assert not terminated
    final_action, _ = controller.predict(obs, state)
    return np.array(observations), np.array([*actions, final_action]), np.array(states)


def test_base_case_is_a_steady_state_with_the_base_outputs():
    state = plant.BASE_STATE[None]
    derivative = plant.derivatives(state, plant.BASE_INPUTS[None], plant.PlantParameters())
    assert np.abs(derivative).max() < 1e-10
    outputs = plant.measurements(state, plant.vapour_composition(state))[0]
    np.testing.assert_allclose(outputs, plant.BASE_OUTPUTS, rtol=2e-3)
    np.testing.assert_allclose(plant.steady_state(0.47, 100.0, 2700.0), plant.BASE_STATE, rtol=1e-9)


def test_steady_state_solver_feasibility():
    target = plant.steady_state(0.63, 130.0, 2850.0)
    derivative = plant.derivatives(target[None], target[None, 4:7], plant.PlantParameters())
    assert np.abs(derivative[0, :4]).max() < 1e-8
    with pytest.raises(ValueError, match="No feasible steady state"):
        plant.steady_state(0.47, 130.0, 2700.0)


def test_pi_holds_the_base_case_for_30_hours():
    _, actions, states = run_pi("base_case")
    # Within float32 rounding of the actions (the action space is float32, as Gymnasium's are).
    np.testing.assert_allclose(states, np.broadcast_to(plant.BASE_STATE, states.shape), atol=1e-4)
    np.testing.assert_allclose(actions, np.broadcast_to(plant.BASE_INPUTS, actions.shape), atol=1e-4)


def test_scenario_one_figures():
    observations, actions, _ = run_pi("feed_composition_step")
    pressure = observations[:, 4]
    assert pressure.max() == pytest.approx(2852.0, abs=5.0)
    assert pressure.argmax() * 0.1 == pytest.approx(5.4, abs=0.3)
    assert observations[-1, 3] == pytest.approx(100.2, abs=0.1)
    np.testing.assert_allclose(actions[-1], [56.1, 81.2, 20.0], atol=0.5)


def test_scenario_two_under_pi_stays_below_shutdown_and_is_slow():
    observations, _, _ = run_pi("production_change")
    assert observations[:, 4].max() < 3000.0
    product = observations[:, 3]
    assert abs(product[-1] - 130.0) < 1.0
    assert abs(product[100] - 130.0) > 1.0  # not yet at 10 h: the PI strategy needs most of the 30 h


def test_environment_checkers_and_registration():
    env = gym.make(ENV_ID)
    assert env.spec is not None and env.spec.max_episode_steps == 300
    assert env.observation_space.shape == (10,) and env.action_space.shape == (3,)
    for scenario in SCENARIOS:
        gym_check_env(TwoPhaseReactorEnv(scenario), skip_render_check=True)
    with pytest.warns(UserWarning, match="symmetric"):  # SB3 recommends [-1, 1] actions; valve % are [0, 100]
        sb3_check_env(TwoPhaseReactorEnv(), warn=True)


def test_reset_is_reproducible_and_random_targets_vary():
    env = TwoPhaseReactorEnv("random_setpoints")
    first = env.reset(seed=3)[1]["targets"]
    again = env.reset(seed=3)[1]["targets"]
    other = env.reset(seed=4)[1]["targets"]
    np.testing.assert_array_equal(first, again)
    assert not np.allclose(first, other)


def test_bad_actions_and_bounds():
    env = TwoPhaseReactorEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"TwoPhaseReactor-v0.*non-finite"):
        env.step(np.array([np.nan, 10.0, 10.0]))
    clipped = TwoPhaseReactorEnv()
    clipped.reset(seed=0)
    env.reset(seed=0)
    np.testing.assert_array_equal(env.step(np.array([150.0, -20.0, 50.0]))[0], clipped.step(np.array([100.0, 0.0, 50.0]))[0])
    with pytest.raises(ValueError, match="scenario"):
        TwoPhaseReactorEnv("meltdown")


@pytest.mark.parametrize("pattern", ["zeros", "full", "random", "bang"])
def test_no_nan_from_valid_action_sequences(pattern):
    rng = np.random.default_rng(0)
    n = 64
    state = np.repeat(plant.BASE_STATE[None], n, axis=0)
    for step in range(300):
        if pattern == "zeros":
            action = np.zeros((n, 3))
        elif pattern == "full":
            action = np.full((n, 3), 100.0)
        elif pattern == "random":
            action = rng.uniform(0, 100, (n, 3))
        else:
            action = np.where(rng.random((n, 3)) < 0.5, 0.0, 100.0)
        state = plant.integrate(state, action, plant.PlantParameters(feed2_max=rng.choice([0.0, 100.0])))
        assert np.isfinite(plant.measurements(state, plant.vapour_composition(state))).all(), step


def test_render_rgb_array():
    env = TwoPhaseReactorEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(5):
        if env.step(env.action_space.sample())[2]:  # random valves may shut the plant down; it stays down
            break
    frame = env.render()
    assert frame is not None and frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 5  # something is drawn


def test_pi_baseline_through_evaluate_policy():
    env = Monitor(gym.make(ENV_ID, scenario="feed_composition_step", max_episode_steps=50))
    controller = MultiloopPI(env=env)
    mean, _ = evaluate_policy(controller, env, n_eval_episodes=2)  # type: ignore[arg-type]
    assert -100.0 < mean < -1.0  # P rises to about 2850 kPa against the base target of 2700
    vectorised = MultiloopPI(scenario="production_change")
    actions, state = vectorised.predict(np.repeat(plant.BASE_OUTPUTS[None], 3, axis=0))
    assert actions.shape == (3, 3) and state[0].shape == (3, 8)


def test_pi_data_collection_is_episode_structured():
    data = collect_pi_data(n_plants=20, n_steps=60, seed=1)
    assert data["observations"].shape == (20, 61, 10) and data["actions"].shape == (20, 60, 3)
    assert data["setpoints"].shape == (20, 60, 3) and data["states"].shape == (20, 61, 8)
    assert (data["lengths"] == 60).all() and np.isfinite(data["observations"]).all()
    assert ((data["actions"] >= 0) & (data["actions"] <= 100)).all()
    assert np.unique(data["setpoints"][:, 0, 0]).size == 20  # each plant gets its own setpoints
    again = collect_pi_data(n_plants=20, n_steps=60, seed=1)
    np.testing.assert_array_equal(again["observations"], data["observations"])
