"""The objective the planners optimise: imagined return of action sequences minus a regularisation
penalty. Planners see only ``objective(actions) -> (returns, info)``; which model or regulariser
sits behind it is this module's business."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any, Protocol

import torch

from regmpc.common.types import RewardFn, StepFn, TerminationFn


class PlanningStep(Protocol):
    """A model's step for planning rollouts; ``begin(n_candidates)`` gives the step function of one
    rollout of ``n_candidates`` sequences per start state (a recurrent model starts its state there).
    A step that samples may also have ``prepare(rows, horizon)``, called before each rollout, to draw
    what the rollout will use (so a compiled rollout draws nothing: see ``models.ParticleStep``)."""

    def begin(self, n_candidates: int) -> StepFn: ...


class Penalty(Protocol):
    def penalty(self, obs_seq: torch.Tensor, act_seq: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor: ...


class Objective(Protocol):
    """Action sequences (B, N, H, A) -> returns (B, N) and an info dict. An objective may also say
    ``compiles_recorded_calls`` (True: calls autograd records run compiled, so a gradient planner scores
    even its last iterate that way); without it a planner assumes False."""

    def __call__(self, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]: ...


class TrajectoryObjective:
    """``G_reg = sum_t r_t - reg_weight * sum_tau penalty(x_tau)`` for B start states at once.

    :param start_obs: (B, O) the states each planning problem starts from.
    :param step: the model's planning step (see :class:`PlanningStep`), on scaled actions.
    :param reward_fn: known reward in environment units; None to use the model's learned reward.
    :param termination_fn: imagined termination; rewards after a terminal step are not counted.
    :param regularizer: anything with ``penalty(obs_seq, act_seq, mask)``; None for no penalty.
    :param reg_weight: the paper's alpha.
    :param unscale_action: maps scaled actions in [-1, 1] to environment units for the reward.
    :param compile: evaluate calls that autograd records (a gradient-based planner's iterations) with
        the rollout compiled (:func:`compiled_rollout`); the others, and any call where compiling fails, eagerly.
    """

    def __init__(
        self,
        start_obs: torch.Tensor,
        step: PlanningStep,
        reward_fn: RewardFn | None = None,
        termination_fn: TerminationFn | None = None,
        regularizer: Penalty | None = None,
        reg_weight: float = 0.0,
        unscale_action: Callable[[torch.Tensor], torch.Tensor] | None = None,
        compile: bool = False,
    ) -> None:
        self.compile = compile
        self.start_obs = start_obs
        self.step = step
        self.reward_fn = reward_fn
        self.termination_fn = termination_fn
        self.regularizer = regularizer if reg_weight != 0.0 else None
        # A tensor, so a compiled rollout takes the weight as an input: a weight that changes between fits
        # (reg_weight_warmup, reg_weight_fade) would otherwise recompile it at every new value, and eagerly
        # after torch's recompile limit (8).
        self.reg_weight = torch.tensor(reg_weight, dtype=torch.float32)
        self.unscale_action = unscale_action

    @property
    def compiles_recorded_calls(self) -> bool:
        return self.compile

    def __call__(self, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]:
        """:param actions: (B, N, H, A) scaled action sequences, N candidates per start state.

        :return: returns (B, N) and info with ``observations`` (B, N, H + 1, O), ``rewards``
            (B, N, H; zero after imagined termination), ``penalty`` (B, N) or None, and ``alive`` (B, N, H),
            1 where no earlier step terminated (None without a termination function).
        """
        n_problems, n_candidates, horizon, _ = actions.shape
        if n_problems != self.start_obs.shape[0]:
            raise ValueError(f"actions are for {n_problems} start states, the objective has {self.start_obs.shape[0]}.")
        prepare = getattr(self.step, "prepare", None)  # optional: a step without one draws as it goes
        if prepare is not None:
            prepare(n_problems * n_candidates, horizon)
        if self.compile and torch.is_grad_enabled():
            return compiled_rollout(self, actions)
        return self.rollout(actions)

    def rollout(self, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]:
        """:meth:`__call__` once the step's random numbers are drawn: nothing here draws, so it compiles whole."""
        n_problems, n_candidates, horizon, _ = actions.shape
        n_rows = n_problems * n_candidates
        flat_actions = actions.reshape(n_rows, horizon, -1)
        # One contiguous (M, A) slice per step, so the model's first product reads it directly.
        step_actions = flat_actions.transpose(0, 1).contiguous()
        obs = self.start_obs.unsqueeze(1).expand(-1, n_candidates, -1).reshape(n_rows, -1)
        observations: list[torch.Tensor] = [obs]
        learned_rewards: list[torch.Tensor] = []
        step_fn = self.step.begin(n_candidates)
        for t in range(horizon):
            obs, learned_reward = step_fn(obs, step_actions[t])
            observations.append(obs)
            if learned_reward is not None:
                learned_rewards.append(learned_reward)
        obs_seq = torch.stack(observations, dim=1)
        # Rewards and termination need no step-by-step loop: one call over all M x H transitions.
        before, after = obs_seq[:, :-1].reshape(n_rows * horizon, -1), obs_seq[:, 1:].reshape(n_rows * horizon, -1)
        env_actions = self.unscale_action(flat_actions) if self.unscale_action is not None else flat_actions
        env_actions = env_actions.reshape(n_rows * horizon, -1)
        if self.reward_fn is not None:
            reward_seq = self.reward_fn(before, env_actions, after).reshape(n_rows, horizon)
        elif learned_rewards:
            reward_seq = torch.stack(learned_rewards, dim=1)
        else:
            raise ValueError("No reward function and the model does not learn the reward.")
        alive_before = None
        if self.termination_fn is not None:
            # A step's reward counts when no earlier step terminated (the terminating step's counts).
            survived = (~self.termination_fn(before, env_actions, after)).reshape(n_rows, horizon).to(obs.dtype)
            alive_before = torch.cat([torch.ones_like(survived[:, :1]), survived[:, :-1].cumprod(dim=1)], dim=1)
            reward_seq = reward_seq * alive_before
        returns = reward_seq.sum(1)
        penalty = None
        if self.regularizer is not None:
            penalty = self.regularizer.penalty(obs_seq[:, :-1], flat_actions, mask=alive_before)
            returns = returns - self.reg_weight * penalty
        info = {
            "observations": obs_seq.reshape(n_problems, n_candidates, horizon + 1, -1),
            "rewards": reward_seq.reshape(n_problems, n_candidates, horizon),
            "penalty": None if penalty is None else penalty.reshape(n_problems, n_candidates),
            "alive": None if alive_before is None else alive_before.reshape(n_problems, n_candidates, horizon),
        }
        return returns.reshape(n_problems, n_candidates), info


_COMPILED: dict[str, Any] = {}  # the compiled rollout of this process, or why compiling failed


def compiled_rollout(objective: TrajectoryObjective, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]:
    """``objective.rollout(actions)`` through ``torch.compile`` (the inductor backend; its backward too).

    The model's weights, the start states and the drawn noise are the compiled graph's inputs, so new
    objectives and refitted models reuse it: one compilation per process and shape of the actions (tens
    of seconds; torch keeps compiled kernels in its on-disk cache). Where compiling fails (no C++
    compiler, a backend error) this warns once and every later call runs eagerly.
    """
    if "failed" in _COMPILED:
        return objective.rollout(actions)
    if "rollout" not in _COMPILED:
        _COMPILED["rollout"] = torch.compile(TrajectoryObjective.rollout, dynamic=False)
    try:
        return _COMPILED["rollout"](objective, actions)
    except Exception as error:  # whatever the compiler raises; the eager call below re-raises the rollout's own errors
        _COMPILED["failed"] = f"{type(error).__name__}: {error}"
        warnings.warn(
            "planning_compile: compiling the planning rollout failed; planning eagerly from now on "
            f"({_COMPILED['failed']:.300})",
            RuntimeWarning,
            stacklevel=2,
        )
        # A failed compilation applied none of the rollout's effects: its drawn noise is still there to use.
        return objective.rollout(actions)


SPREAD_MEASURES = ("state_spread", "return_std")  # what an exploration bonus rewards the spread of


class ParticleObjective:
    """Average return over ``n_particles`` propagated copies of every candidate (PETS).

    Wraps an objective whose step function treats each run of ``n_particles`` consecutive rows as
    the particles of one candidate; returns, rewards, observations and penalties are averaged.

    :param spread_bonus: adds ``spread_bonus`` times the particles' spread to every return. Under TS-inf or
        TS-1 an ensemble's particles spread where its members disagree, so the bonus rewards plans into what
        the model does not know (optimism, for exploration); the reported rewards are the model's alone, the
        spread (B, N) is info's ``spread``.
    :param spread_scale: (O,) the units of the states' spread (None: the observation's own units).
    :param spread_measure: what spreads. "state_spread": the sum over the horizon's predicted states of their
        variance across a candidate's particles, averaged over the observation's entries, each in units of
        ``spread_scale``, each state weighted by the share of particles that have not terminated before it.
        "return_std": the standard deviation across a candidate's particles of their predicted returns (the
        rewards without the penalty, in reward units), so the bonus is an upper confidence bound on the return:
        it rewards what the members disagree a plan would earn, not any novelty.
    """

    def __init__(
        self,
        inner: TrajectoryObjective,
        n_particles: int,
        spread_bonus: float = 0.0,
        spread_scale: torch.Tensor | None = None,
        spread_measure: str = "state_spread",
    ) -> None:
        if spread_measure not in SPREAD_MEASURES:
            raise ValueError(f"spread_measure must be one of {SPREAD_MEASURES}, got {spread_measure!r:.100}.")
        self.inner, self.n_particles = inner, n_particles
        self.spread_bonus, self.spread_scale, self.spread_measure = spread_bonus, spread_scale, spread_measure

    @property
    def compiles_recorded_calls(self) -> bool:
        return self.inner.compiles_recorded_calls

    def __call__(self, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]:
        n_problems, n_candidates = actions.shape[:2]
        returns, info = self.inner(actions.repeat_interleave(self.n_particles, dim=1))

        def by_particle(value: torch.Tensor) -> torch.Tensor:
            return value.reshape(n_problems, n_candidates, self.n_particles, *value.shape[2:])

        def average(value: torch.Tensor | None) -> torch.Tensor | None:
            return None if value is None else by_particle(value).mean(2)

        averaged = {key: average(value) for key, value in info.items()}
        mean_returns = by_particle(returns).mean(2)
        if self.spread_bonus:
            if self.spread_measure == "return_std":
                # Clamped so that a candidate whose particles agree has a zero gradient, not 0 / 0.
                spread = by_particle(info["rewards"]).sum(-1).var(dim=2, unbiased=False).clamp_min(1e-12).sqrt()
            else:
                spread = self._state_spread(by_particle(info["observations"]), averaged.get("alive"))
            mean_returns = mean_returns + self.spread_bonus * spread
            averaged["spread"] = spread
        return mean_returns, averaged

    def _state_spread(self, observations: torch.Tensor, alive: torch.Tensor | None) -> torch.Tensor:
        """(B, N) "state_spread" of particles' observations (B, N, P, H + 1, O) and their share alive (B, N, H)."""
        states = observations[:, :, :, 1:]  # the predicted ones
        if self.spread_scale is not None:
            states = states / self.spread_scale
        spread = states.var(dim=2, unbiased=False).mean(-1)  # (B, N, H)
        if alive is not None:  # a state counts for the share of particles still alive there
            spread = spread * alive
        return spread.sum(-1)
