"""Ricker's multiloop PI strategy for the two-phase reactor (te_4_pi): the human-engineered baseline."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from regmpc_envs.reactor_plant import SAMPLE_TIME, valve_positions_from_measurements

# (gain Kc, integral time tau_I in h) of the velocity-form loops.
PRODUCT_LOOP = (0.1, 1.0)  # F4 -> feed-1 valve u1
PRESSURE_LOOP = (-0.25, 1.5)  # P -> purge valve u3
COMPOSITION_LOOP = (2.0, 3.0)  # mol % A in the purge (analyser) -> feed-2 valve u2
OVERRIDE_LOOP = (0.7, 3.0)  # P against 2900 kPa -> lowers the F4 setpoint
OVERRIDE_PRESSURE = 2900.0
# Controller memory, one row per plant: valve commands u1..u3, previous errors of F4, P, A and
# of the override, and the override's accumulated output.
MEMORY_SIZE = 8


def _velocity_step(gains: tuple[float, float], error: np.ndarray, previous: np.ndarray, dt: float) -> np.ndarray:
    gain, integral_time = gains
    return gain * (error - previous + dt * error / integral_time)


class MultiloopPI:
    """The multiloop PI strategy with its pressure override, with SB3's ``predict`` interface.

    Setpoints are (F4 kmol/h, P kPa, mol % A in the purge). Give them directly, or an environment
    (its current targets are read at every call, so per-episode random targets are followed), or
    a scenario name. The controller state travels in ``predict``'s ``state`` like an RNN's, so
    ``evaluate_policy`` runs it unchanged; it is reset from the measurements where
    ``episode_start`` is true (velocity form, previous errors zero, valve commands read back from
    the measured flows).

    :param setpoints: (3,) or (n, 3) targets; or a callable returning them.
    """

    def __init__(
        self,
        setpoints: np.ndarray | tuple[float, float, float] | Callable[[], np.ndarray] | None = None,
        env: object | None = None,
        scenario: str | None = None,
        dt: float = SAMPLE_TIME,
    ) -> None:
        if sum(x is not None for x in (setpoints, env, scenario)) != 1:
            raise ValueError("MultiloopPI needs exactly one of setpoints=, env= or scenario=.")
        if env is not None:
            plant = getattr(env, "unwrapped", env)
            if not hasattr(plant, "targets"):
                raise ValueError(f"{env} is not a TwoPhaseReactor environment (it has no targets).")
            self._setpoints: Callable[[], np.ndarray] = lambda: np.asarray(plant.targets, dtype=np.float64)
        elif scenario is not None:
            from regmpc_envs.two_phase_reactor import SCENARIOS

            if scenario not in SCENARIOS or SCENARIOS[scenario].targets is None:
                fixed = [name for name, s in SCENARIOS.items() if s.targets is not None]
                raise ValueError(f"Scenario {scenario!r} has no fixed targets; choose one of {fixed} or pass env=.")
            targets = np.asarray(SCENARIOS[scenario].targets, dtype=np.float64)
            self._setpoints = lambda: targets
        elif callable(setpoints):
            self._setpoints = setpoints
        else:
            fixed_setpoints = np.asarray(setpoints, dtype=np.float64)
            self._setpoints = lambda: fixed_setpoints
        self.dt = dt

    @staticmethod
    def initial_memory(obs: np.ndarray) -> np.ndarray:
        """Controller memory (n, 8) for plants starting from measurements ``obs`` (n, 10)."""
        memory = np.zeros((obs.shape[0], MEMORY_SIZE))
        memory[:, :3] = valve_positions_from_measurements(obs)
        return memory

    def act(self, obs: np.ndarray, memory: np.ndarray, setpoints: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """One controller sample for n plants: valve commands (n, 3) and the updated memory (n, 8)."""
        targets = np.broadcast_to(self._setpoints() if setpoints is None else setpoints, (obs.shape[0], 3))
        memory = memory.copy()
        commands, previous, override = memory[:, :3], memory[:, 3:7], memory[:, 7]
        product, pressure, a_percent = obs[:, 3], obs[:, 4], obs[:, 6]

        override_error = OVERRIDE_PRESSURE - pressure
        override = np.minimum(override + _velocity_step(OVERRIDE_LOOP, override_error, previous[:, 3], self.dt), 0.0)
        errors = np.stack([targets[:, 0] + override - product, targets[:, 1] - pressure, targets[:, 2] - a_percent], axis=1)
        commands[:, 0] += _velocity_step(PRODUCT_LOOP, errors[:, 0], previous[:, 0], self.dt)
        commands[:, 2] += _velocity_step(PRESSURE_LOOP, errors[:, 1], previous[:, 1], self.dt)
        commands[:, 1] += _velocity_step(COMPOSITION_LOOP, errors[:, 2], previous[:, 2], self.dt)
        np.clip(commands, 0.0, 100.0, out=commands)
        memory[:, :3] = commands
        memory[:, 3:6] = errors
        memory[:, 6] = override_error
        memory[:, 7] = override
        return commands.copy(), memory

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """SB3-style: valve commands for one observation (10,) or a batch (n, 10), and the next state.
        Observations that carry the targets (13 values, ``observe_targets``) use those as setpoints."""
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        obs = np.atleast_2d(obs)
        observed_targets = obs[:, 10:13] if obs.shape[1] == 13 else None
        obs = obs[:, :10]
        fresh = self.initial_memory(obs)
        if state is None:
            memory = fresh
        else:
            memory = np.array(state[0], dtype=np.float64)
            if memory.shape != fresh.shape:
                raise ValueError(f"MultiloopPI state has shape {memory.shape}, expected {fresh.shape}.")
            if episode_start is not None:
                restart = np.asarray(episode_start, dtype=bool).reshape(-1)
                memory[restart] = fresh[restart]
        actions, memory = self.act(obs, memory, observed_targets)
        actions = actions.astype(np.float32)
        return (actions[0] if single else actions), (memory,)
