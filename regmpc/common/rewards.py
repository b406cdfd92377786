"""Known reward and termination functions: the environment's own, else looked up by environment id.

An environment of this project offers its reward one way, ``env.torch_reward_functions()`` ->
``(reward_fn, termination_fn)``; Gymnasium's own tasks (and gear-30 Ant, which is Gymnasium's Ant
with the same observations) are registered here by id. Nothing here imports an environment.

The paper assumes the reward is a known function of observations and actions. Each function here
takes ``(obs, action, next_obs)`` batched on the first dimensions, actions in the environment's own
units, and returns rewards (...,) or terminated flags (...,) as torch tensors.

Where Gymnasium's reward uses something the observation does not hold, the function uses an
observable proxy, documented in ``RewardSpec.note`` and bounded by the tests:
the MuJoCo locomotion tasks reward ``(x_after - x_before) / dt``, and x is not observed, so the
mean of the root's x velocity (``qvel[0]``, part of the observation) before and after the step
stands in: the trapezoid rule for the displacement over the step's sub-steps.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass
from typing import Any

import torch

from regmpc.common.types import RewardFn, TerminationFn


@dataclass(frozen=True)
class RewardSpec:
    """A task's reward, optional termination, and whether the reward is exact or a proxy."""

    reward_fn: RewardFn
    termination_fn: TerminationFn | None = None
    exact: bool = True
    note: str = ""
    origin: dict[str, Any] | None = None
    """Where to find the functions again, as plain data (what a saved agent stores instead of code):
    ``{"registered": id}`` or ``{"env": id, "kwargs": {...}}``."""


_REGISTRY: dict[str, RewardSpec] = {}


def register_reward(env_id: str, spec: RewardSpec) -> None:
    """Make ``spec`` the reward the agents use for ``env_id`` (replaces an earlier entry)."""
    _REGISTRY[env_id] = spec


def get_reward_spec(env_id: str | None) -> RewardSpec | None:
    """The registered reward for ``env_id``, or None when the model has to learn it."""
    return _REGISTRY.get(env_id) if env_id else None


def registered_reward_ids() -> list[str]:
    return sorted(_REGISTRY)


def named_reward(name: str) -> RewardSpec:
    """The reward registered as ``name`` (an environment id, or a planning variant such as
    ``"HalfCheetah-v5/upright"``), with its origin set so a saved agent finds it again."""
    spec = get_reward_spec(name)
    if spec is None:
        known = ", ".join(registered_reward_ids())
        raise ValueError(f"reward_fn {name!r} names no registered reward; the registered ones are {known}.")
    return dataclasses.replace(spec, origin={"registered": name})


def _control_cost(action: torch.Tensor, weight: float) -> torch.Tensor:
    return weight * (action**2).sum(-1)


def _mean_velocity(obs: torch.Tensor, next_obs: torch.Tensor, index: int) -> torch.Tensor:
    return 0.5 * (obs[..., index] + next_obs[..., index])


def _in_open_range(x: torch.Tensor, low: float, high: float) -> torch.Tensor:
    return (x > low) & (x < high)


# HalfCheetah-v5: obs = qpos[1:] (8) + qvel (9); obs[8] is the root's x velocity.
def half_cheetah_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    return _mean_velocity(obs, next_obs, 8) - _control_cost(action, 0.1)


# For planning only: the cheetah pitched past pi/2 has its back to the ground, where it stays, and a
# plan that flips it can still look fast to a model over the horizon; flips cost HalfCheetah runs their
# gait in most of the episodes where they happen (benchmarks/LOG.md, "flips").
HALF_CHEETAH_UPRIGHT_PITCH = torch.pi / 2  # rad, observation 1 (the root's rotation about y)
HALF_CHEETAH_TILT_COST = 10.0  # reward per step per radian of pitch beyond it


def _tilt(obs: torch.Tensor, limit: float) -> torch.Tensor:
    return (obs[..., 1].abs() - limit).clamp(min=0.0)


def half_cheetah_upright_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    return half_cheetah_reward(obs, action, next_obs) - HALF_CHEETAH_TILT_COST * _tilt(next_obs, HALF_CHEETAH_UPRIGHT_PITCH)


# The per-step cost above keeps charging a cheetah already on its back, so its plans chase an escape
# instead of running. Seed 0's flipping plans (benchmarks/halfcheetah_flips.py) reared up at the end
# of the horizon, where nothing after pays for it. The difference of a potential (Ng et al., 1999)
# charges only the tilt a step adds: over a plan it sums to a cost on the tilt the plan ends with,
# less the tilt it started with.
HALF_CHEETAH_LEVEL_PITCH = 1.0  # rad; seed 1's and 2's running gaits stayed within about 1.5
HALF_CHEETAH_TILT_POTENTIAL = 20.0  # reward per radian of tilt beyond it that a step adds


def half_cheetah_tilt_shaped_reward(
    obs: torch.Tensor,
    action: torch.Tensor,
    next_obs: torch.Tensor,
    potential: float = HALF_CHEETAH_TILT_POTENTIAL,
    level: float = HALF_CHEETAH_LEVEL_PITCH,
) -> torch.Tensor:
    """HalfCheetah-v5's reward less ``potential`` per rad of tilt beyond ``level`` rad that the step adds."""
    added_tilt = _tilt(next_obs, level) - _tilt(obs, level)
    return half_cheetah_reward(obs, action, next_obs) - potential * added_tilt


def half_cheetah_shaped_upright_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    return half_cheetah_tilt_shaped_reward(obs, action, next_obs)


# Ant-v5: obs = qpos[2:] (13) + qvel (14) + clipped contact forces (78); obs[0] is z, obs[13] x velocity.
ANT_HEALTHY_Z = (0.2, 1.0)  # m, the torso heights Ant-v5 counts as healthy
ANT_CONTROL_COST = 0.5  # Ant-v5's ctrl_cost_weight


def ant_healthy(next_obs: torch.Tensor) -> torch.Tensor:
    low, high = ANT_HEALTHY_Z
    return torch.isfinite(next_obs).all(-1) & (next_obs[..., 0] >= low) & (next_obs[..., 0] <= high)


def ant_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    contact_cost = 5e-4 * (next_obs[..., 27:] ** 2).sum(-1)
    healthy = ant_healthy(next_obs).to(next_obs.dtype)
    return _mean_velocity(obs, next_obs, 13) + healthy - _control_cost(action, ANT_CONTROL_COST) - contact_cost


def ant_forward_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    """The paper's Ant objective: forward velocity less the control cost, no healthy bonus."""
    return _mean_velocity(obs, next_obs, 13) - _control_cost(action, ANT_CONTROL_COST)


def ant_termination(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    return ~ant_healthy(next_obs)


# Hopper-v5: obs = qpos[1:] (5) + clip(qvel, -10, 10) (6); obs[0] z, obs[1] torso angle, obs[5] x velocity.
def hopper_healthy(next_obs: torch.Tensor) -> torch.Tensor:
    state_ok = _in_open_range(next_obs[..., 1:], -100.0, 100.0).all(-1)
    return state_ok & (next_obs[..., 0] > 0.7) & _in_open_range(next_obs[..., 1], -0.2, 0.2)


def hopper_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    return _mean_velocity(obs, next_obs, 5) + hopper_healthy(next_obs).to(next_obs.dtype) - _control_cost(action, 1e-3)


def hopper_termination(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    return ~hopper_healthy(next_obs)


# Walker2d-v5: obs = qpos[1:] (8) + clip(qvel, -10, 10) (9); obs[0] z, obs[1] angle, obs[8] x velocity.
def walker_healthy(next_obs: torch.Tensor) -> torch.Tensor:
    return _in_open_range(next_obs[..., 0], 0.8, 2.0) & _in_open_range(next_obs[..., 1], -1.0, 1.0)


def walker_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    return _mean_velocity(obs, next_obs, 8) + walker_healthy(next_obs).to(next_obs.dtype) - _control_cost(action, 1e-3)


def walker_termination(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    return ~walker_healthy(next_obs)


# Pusher-v5: obs = qpos[:7], qvel[:7], tips_arm (3), object (3), goal (3); reward on the post-step state.
def pusher_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    tip, obj, goal = next_obs[..., 14:17], next_obs[..., 17:20], next_obs[..., 20:23]
    near = torch.linalg.vector_norm(obj - tip, dim=-1)
    dist = torch.linalg.vector_norm(obj - goal, dim=-1)
    return -0.5 * near - dist - _control_cost(action, 0.1)


# InvertedPendulum-v5: obs = [cart x, pole angle, velocities]; +1 per step until |angle| > 0.2.
def inverted_pendulum_termination(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    return ~torch.isfinite(next_obs).all(-1) | (next_obs[..., 1].abs() > 0.2)


def inverted_pendulum_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    return (~inverted_pendulum_termination(obs, action, next_obs)).to(next_obs.dtype)


# Pendulum-v1: obs = [cos th, sin th, th_dot]; the cost is on the pre-step state and the clipped torque.
def pendulum_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
    theta = torch.atan2(obs[..., 1], obs[..., 0])
    torque = action[..., 0].clamp(-2.0, 2.0)
    return -(theta**2 + 0.1 * obs[..., 2] ** 2 + 0.001 * torque**2)


_VELOCITY_PROXY = "forward reward: mean of the root's x velocity (qvel[0]) before and after the step, for x displacement / dt"

for _env_id, _spec in {
    "HalfCheetah-v5": RewardSpec(half_cheetah_reward, None, exact=False, note=_VELOCITY_PROXY),
    "HalfCheetah-v5/upright": RewardSpec(
        half_cheetah_upright_reward,
        None,
        exact=False,
        note=_VELOCITY_PROXY + f"; less {HALF_CHEETAH_TILT_COST:g} a step per radian of pitch beyond pi/2 (planning only)",
    ),
    "HalfCheetah-v5/upright-shaped": RewardSpec(
        half_cheetah_shaped_upright_reward,
        None,
        exact=False,
        note=_VELOCITY_PROXY
        + f"; less {HALF_CHEETAH_TILT_POTENTIAL:g} per radian a step adds to the pitch beyond {HALF_CHEETAH_LEVEL_PITCH:g} rad"
        " (planning only)",
    ),
    "Ant-v5": RewardSpec(ant_reward, ant_termination, exact=False, note=_VELOCITY_PROXY),
    "Hopper-v5": RewardSpec(hopper_reward, hopper_termination, exact=False, note=_VELOCITY_PROXY + "; qvel clipped at 10"),
    "Walker2d-v5": RewardSpec(walker_reward, walker_termination, exact=False, note=_VELOCITY_PROXY + "; qvel clipped at 10"),
    "Pusher-v5": RewardSpec(pusher_reward),
    "InvertedPendulum-v5": RewardSpec(inverted_pendulum_reward, inverted_pendulum_termination),
    "Pendulum-v1": RewardSpec(pendulum_reward),
}.items():
    register_reward(_env_id, _spec)

# gear-30 Ant is Gymnasium's Ant with a fifth of its motors' gear (30, not 150): the same observations and reward.
register_reward("regmpc/AntGear30-v5", _REGISTRY["Ant-v5"])
# The paper's objective, paid by regmpc/AntGear30Forward-v5, or planned on while the env pays Ant-v5's reward
# (reward_fn="regmpc/AntGear30Forward-v5"): without the +1 a step for staying up, standing still earns nothing.
register_reward(
    "regmpc/AntGear30Forward-v5", RewardSpec(ant_forward_reward, ant_termination, exact=False, note=_VELOCITY_PROXY)
)


def known_reward(vec_env: Any) -> RewardSpec | None:
    """The reward the agents use for the first environment of ``vec_env`` (a VecEnv): its own
    ``torch_reward_functions()``, else the one registered for its id, else None (the model learns it).

    Both are written for the environment's own observations: when a wrapper changes the
    observation space they do not apply, and None is returned with a warning.
    """
    try:
        unwrapped = vec_env.get_attr("unwrapped", [0])[0]
        own_space = unwrapped.observation_space
    except (AttributeError, IndexError):
        own_space = vec_env.observation_space
    try:
        spec = vec_env.get_attr("spec", [0])[0]
    except (AttributeError, IndexError):
        spec = None
    env_id = spec.id if spec is not None else None
    if own_space.shape != vec_env.observation_space.shape:
        warnings.warn(
            f"A wrapper changed {env_id or 'the environment'}'s observations from shape {own_space.shape} to "
            f"{vec_env.observation_space.shape}, so its registered reward function does not apply.",
            stacklevel=3,
        )
        return None
    try:
        provided = vec_env.env_method("torch_reward_functions", indices=[0])[0]
    except AttributeError:
        provided = None
    if provided is not None:
        kwargs = dict(getattr(spec, "kwargs", None) or {})
        reward_fn, termination_fn = provided
        return RewardSpec(reward_fn, termination_fn, origin={"env": env_id, "kwargs": kwargs} if env_id else None)
    return named_reward(env_id) if env_id and get_reward_spec(env_id) is not None else None


def find_registered(function: Any) -> dict[str, Any] | None:
    """``{"registered": id, "part": "reward_fn" | "termination_fn"}`` for a registered function, else None."""
    for env_id, spec in _REGISTRY.items():
        for part in ("reward_fn", "termination_fn"):
            if function is not None and getattr(spec, part) is function:
                return {"registered": env_id, "part": part}
    return None
