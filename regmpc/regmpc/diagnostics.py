"""Where the return is lost: how the model, the reward function and the regulariser that planned a
real episode do on that episode, which none of them has been fitted on yet."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import torch

from regmpc.common.denormals import flush_denormals

if TYPE_CHECKING:
    from regmpc.regmpc.policies import MPCPolicy

PREDICTION_STEPS = (1, 5, 10, 30)
# What a Gymnasium MuJoCo v5 environment's observation_structure names but leaves out of the observation.
_NOT_OBSERVED = ("skipped_qpos",)


def observation_groups(vec_env: Any) -> dict[str, tuple[int, int]]:
    """Named slices ``{name: (start, stop)}`` of the first environment's observation, from Gymnasium's
    MuJoCo v5 ``observation_structure`` in observation order (Ant-v5: qpos 0-13, qvel 13-27, cfrc_ext
    27-105), entries after them (a subclass's additions, such as HalfCheetahDisplacement-v5's
    displacement) as "rest". Empty when the environment does not describe its observation or a
    wrapper changed the observation's shape, so no group would be trustworthy.
    """
    try:
        structure = vec_env.get_attr("observation_structure", [0])[0]
        own_shape = vec_env.get_attr("unwrapped", [0])[0].observation_space.shape
    except (AttributeError, IndexError):
        return {}
    size = vec_env.observation_space.shape
    if not isinstance(structure, dict) or own_shape != size or len(size) != 1:
        return {}
    groups, start = {}, 0
    for name, count in structure.items():
        if name in _NOT_OBSERVED or not isinstance(count, int) or count <= 0:
            continue
        groups[str(name)], start = (start, start + count), start + count
    if start > size[0]:
        return {}
    if start < size[0]:
        groups["rest"] = (start, size[0])
    return groups


@flush_denormals()
@torch.no_grad()
def episode_diagnostics(
    policy: MPCPolicy, episode: dict[str, torch.Tensor], groups: dict[str, tuple[int, int]] | None = None
) -> dict[str, float | list[float]]:
    """Diagnostics of one real episode (``observations`` (T, O), ``actions`` (T, A) scaled,
    ``next_observations`` (T, O), ``rewards`` (T,)):

    - ``model_error_<k>``: the model's k-step open-loop prediction from every step with k real
      steps after it, on the episode's own actions, as mean squared error per observation in
      units of that observation's variance over the episode (1.0: no better than its mean);
      PETS's ensemble predicts with its members' mean, a recurrent model from a fresh state;
      ``model_error_<k>_per_obs`` the same per observation dimension (O values; their mean is
      ``model_error_<k>``), to see which part of the state the model loses first; and for each of
      ``groups`` (``observation_groups``), ``model_error_<k>_<name>``, the mean over its slice, so
      that a group of nearly constant observations (Ant's contact forces) does not hide the others.
    - ``reward_error``: RMS error of the reward function (or the model's learned reward, one
      step ahead) on the episode's transitions, over the standard deviation of its rewards.
    - ``penalty_executed``: the regulariser's mean penalty per window along the executed episode.
    - ``observed_min_per_obs`` / ``observed_max_per_obs``: each observation's range over the
      episode (O values each), to tell a state the data had never held (a cheetah on its back: its
      pitch past pi/2) from a model's error.
    """
    obs, actions, next_obs, rewards = (episode[key] for key in ("observations", "actions", "next_observations", "rewards"))
    steps = len(obs)
    result: dict[str, float | list[float]] = {}
    spread = torch.cat([obs, next_obs[-1:]]).var(0).clamp_min(1e-8)
    path = torch.cat([obs, next_obs[-1:]])  # o_0 .. o_T
    for k in PREDICTION_STEPS:
        starts = steps - k + 1
        if starts < 1:
            continue
        step = policy.dynamics.planning_step(policy._empty_history(starts), 1, "expectation").begin(1)
        predicted, learned_reward = path[:starts], None
        for offset in range(k):
            predicted, reward = step(predicted, actions[offset : offset + starts])
            learned_reward = reward if offset == 0 else learned_reward
        per_obs = (((predicted - path[k : k + starts]) ** 2) / spread).mean(0)
        result[f"model_error_{k}"] = float(per_obs.mean())
        result[f"model_error_{k}_per_obs"] = per_obs.tolist()
        for name, (start, stop) in (groups or {}).items():
            result[f"model_error_{k}_{name}"] = float(per_obs[start:stop].mean())
        if k == 1 and policy.settings.reward_fn is None and learned_reward is not None:
            result["reward_error"] = _relative_rms(learned_reward, rewards)
    result["observed_min_per_obs"], result["observed_max_per_obs"] = path.amin(0).tolist(), path.amax(0).tolist()
    if policy.settings.reward_fn is not None:
        result["reward_error"] = _relative_rms(policy.settings.reward_fn(obs, policy.env_action(actions), next_obs), rewards)
    if policy.regularizer is not None and steps >= policy.regularizer.window:
        windows = steps - policy.regularizer.window + 1
        result["penalty_executed"] = float(policy.regularizer.penalty(obs[None], actions[None])[0]) / windows
    return result


def _relative_rms(predicted: torch.Tensor, actual: torch.Tensor) -> float:
    error = float(((predicted.reshape(-1) - actual) ** 2).mean().sqrt())
    return error / max(float(actual.std()), 1e-8) if len(actual) > 1 else error
