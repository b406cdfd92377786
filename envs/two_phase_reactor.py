"""``regmpc/TwoPhaseReactor-v0``: Ricker's two-phase reactor as a Gymnasium environment.

One step is one controller sample of 0.1 h (inputs held, 50 Euler sub-steps); an episode is 300
steps (30 h). Observation: the 10 measurements in physical units, in this order: F1, F2, F3, F4
(kmol/h), P (kPa), liquid level (%), mol % A, B, C in the purge (sampled analyser, one sample of
dead time), operating cost ($/kmol). Action: the commanded positions (%) of the feed-1, feed-2
and purge valves, Box [0, 100]; out-of-range commands are clipped, non-finite ones are an error.

Reward: ``-((F4 - F4*) / 30)^2 - ((P - P*) / 150)^2 - ((A - A*) / 16)^2`` against the scenario's
targets (scales from the squared-distance objective of the reference notes). P >= 3000 kPa is a
shutdown: the episode terminates and the step's reward is lowered by ``shutdown_penalty`` (100).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from regmpc_envs.actions import checked_action
from regmpc_envs.reactor_plant import (
    BASE_STATE,
    FEED1_COMPOSITION,
    PC_EXPONENT,
    RATE_CONSTANT,
    SAMPLE_TIME,
    SHUTDOWN_PRESSURE,
    PlantParameters,
    integrate,
    measurements,
    vapour_composition,
)

BASE_TARGETS = (100.0, 2700.0, 47.0)
REWARD_SCALES = (30.0, 150.0, 16.0)
TARGET_INDICES = (3, 4, 6)  # F4, P, mol % A in the observation
RANDOM_TARGET_RANGES = ((90.0, 130.0), (2600.0, 2880.0), (40.0, 65.0))


@dataclass(frozen=True)
class Scenario:
    """A disturbance and the targets (F4, P, mol % A) the controller must hold or reach."""

    description: str
    targets: tuple[float, float, float] | None
    feed1_a: float = FEED1_COMPOSITION[0]
    feed2_max: float = 100.0
    kinetics_drift: bool = False

    def parameters(self, time_h: float) -> PlantParameters:
        drift = min(time_h / 48.0, 1.0) if self.kinetics_drift else 0.0
        return PlantParameters(
            feed1_a=self.feed1_a,
            feed2_max=self.feed2_max,
            rate_constant=RATE_CONSTANT - 0.0002 * drift,
            pc_exponent=PC_EXPONENT - 0.1 * drift,
        )


SCENARIOS: dict[str, Scenario] = {
    "base_case": Scenario("No disturbance: hold the base case", BASE_TARGETS),
    "production_change": Scenario(
        "Scenario II: raise F4 from 100 to 130 kmol/h, P 2850 kPa, 63 mol % A", (130.0, 2850.0, 63.0)
    ),
    "feed_composition_step": Scenario(
        "Scenario I: feed-1 A fraction steps 0.485 -> 0.45 at t = 0", BASE_TARGETS, feed1_a=0.45
    ),
    "feed2_loss": Scenario("Loss of feed 2 (its valve cannot open)", BASE_TARGETS, feed2_max=0.0),
    "kinetics_drift": Scenario("Rate constant and Pc exponent drift down over 48 h", BASE_TARGETS, kinetics_drift=True),
    "random_setpoints": Scenario("Targets drawn uniformly per episode, for data collection", None),
}


def reactor_reward(targets: np.ndarray | torch.Tensor | None, shutdown_penalty: float = 100.0):
    """Torch reward and termination functions ``(obs, action, next_obs)``: for fixed ``targets``, or
    (None) for the targets the observation carries in its last three columns (``observe_targets``)."""
    target = None if targets is None else torch.as_tensor(np.asarray(targets), dtype=torch.float64)
    scales = torch.tensor(REWARD_SCALES, dtype=torch.float64)
    index = list(TARGET_INDICES)

    def reward_fn(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        wanted = next_obs[..., 10:13] if target is None else target.to(next_obs)
        distance = (((next_obs[..., index] - wanted) / scales.to(next_obs)) ** 2).sum(-1)
        return -distance - shutdown_penalty * (next_obs[..., 4] >= SHUTDOWN_PRESSURE).to(next_obs.dtype)

    def termination_fn(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        return next_obs[..., 4] >= SHUTDOWN_PRESSURE

    return reward_fn, termination_fn


class TwoPhaseReactorEnv(gym.Env):
    """Ricker's two-phase reactor (see the module docstring for spaces, reward and termination).

    :param scenario: one of ``SCENARIOS``: "production_change" (default, the paper's Scenario II),
        "feed_composition_step" (Scenario I), "feed2_loss", "kinetics_drift", "random_setpoints"
        (targets drawn per episode) or "base_case" (no disturbance).
    :param render_mode: None or "rgb_array" (a matplotlib figure of the measurements and valves).
    :param shutdown_penalty: subtracted from the reward of the step that reaches 3000 kPa.
    :param observe_targets: append the episode's targets (F4*, P*, A*) to the observation (13
        values), so a planner's reward follows them; default: when they are drawn per episode
        ("random_setpoints"), where a fixed reward could not know them.

    ``info`` holds ``state`` (the true 8-state: N_A, N_B, N_C, N_D, X1..X4), ``time_h``, ``targets``
    and ``shutdown`` (True from the step the pressure reached 3000 kPa; ``pressure`` then says how
    high). A shut-down plant stays down: stepping it again raises until ``reset``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        scenario: str = "production_change",
        render_mode: str | None = None,
        shutdown_penalty: float = 100.0,
        observe_targets: bool | None = None,
    ):
        if scenario not in SCENARIOS:
            raise ValueError(f"Unknown reactor scenario {scenario!r}; choose one of {', '.join(SCENARIOS)}.")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"TwoPhaseReactor-v0 renders only 'rgb_array', got render_mode={render_mode!r}.")
        self.scenario_name, self.scenario = scenario, SCENARIOS[scenario]
        self.render_mode = render_mode
        self.shutdown_penalty = shutdown_penalty
        self.observe_targets = self.scenario.targets is None if observe_targets is None else observe_targets
        if self.scenario.targets is None and not self.observe_targets:
            raise ValueError(
                "scenario='random_setpoints' draws its targets per episode: they must be observed (observe_targets=True) "
                "for a reward function of the observation to follow them."
            )
        self.observation_space = spaces.Box(-np.inf, np.inf, (13 if self.observe_targets else 10,), np.float64)
        self.action_space = spaces.Box(0.0, 100.0, (3,), np.float32)
        self.targets = np.array(self.scenario.targets or BASE_TARGETS)
        self._reward_functions = reactor_reward(None if self.observe_targets else self.targets, shutdown_penalty)
        self._shut_down = False
        self._state = BASE_STATE[None].copy()
        self._time = 0.0
        self._analysed = vapour_composition(self._state)
        self._history: list[tuple[np.ndarray, np.ndarray]] = []

    def torch_reward_functions(self):
        """(reward_fn, termination_fn) in torch for planners: the reward ``step`` pays."""
        return self._reward_functions

    def _observation(self) -> np.ndarray:
        measured = measurements(self._state, self._analysed)[0]
        return np.concatenate([measured, self.targets]) if self.observe_targets else measured

    def _info(self) -> dict[str, Any]:
        info = {
            "state": self._state[0].copy(),
            "time_h": self._time,
            "targets": self.targets.copy(),
            "shutdown": self._shut_down,
        }
        if self._shut_down:
            info["pressure"] = float(self._history[-1][0][4])
        return info

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._state = BASE_STATE[None].copy()
        self._time = 0.0
        self._analysed = vapour_composition(self._state)  # at t = 0 the analyser reports the current one
        if self.scenario.targets is None:
            self.targets = np.array([self.np_random.uniform(low, high) for low, high in RANDOM_TARGET_RANGES])
        self._shut_down = False
        obs = self._observation()
        self._history = [(obs, np.full(3, np.nan))]
        return obs, self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._shut_down:
            raise RuntimeError(
                f"TwoPhaseReactor-v0 shut down at {self._history[-1][0][4]:.0f} kPa (limit {SHUTDOWN_PRESSURE:.0f}): "
                "the episode has terminated; call reset() before stepping again."
            )
        command = checked_action("TwoPhaseReactor-v0", action, self.action_space, "valve commands in %")
        sampled = vapour_composition(self._state)  # reported at the next sample: one sample of dead time
        self._state = integrate(self._state, command[None], self.scenario.parameters(self._time))
        self._time += SAMPLE_TIME
        self._analysed = sampled
        obs = self._observation()
        reward_fn, termination_fn = self._reward_functions  # the planners' reward, exactly
        before, after = torch.as_tensor(self._history[-1][0]), torch.as_tensor(obs)
        reward = float(reward_fn(before, torch.as_tensor(command), after))
        terminated = bool(termination_fn(before, torch.as_tensor(command), after))
        self._shut_down = terminated
        self._history.append((obs, command))
        return obs, reward, terminated, False, self._info()

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        from regmpc_envs.reactor_render import draw_history

        return draw_history(self._history, self.targets)
