"""Where the return is lost: how the model, the reward function and the regulariser that planned a
real episode do on that episode, which none of them has been fitted on yet."""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from regmpc.common.denormals import flush_denormals

if TYPE_CHECKING:
    from regmpc.regmpc.policies import MPCPolicy

PREDICTION_STEPS = (1, 5, 10, 30)


@flush_denormals()
@torch.no_grad()
def episode_diagnostics(policy: MPCPolicy, episode: dict[str, torch.Tensor]) -> dict[str, float | list[float]]:
    """Diagnostics of one real episode (``observations`` (T, O), ``actions`` (T, A) scaled,
    ``next_observations`` (T, O), ``rewards`` (T,)):

    - ``model_error_<k>``: the model's k-step open-loop prediction from every step with k real
      steps after it, on the episode's own actions, as mean squared error per observation in
      units of that observation's variance over the episode (1.0: no better than its mean);
      PETS's ensemble predicts with its members' mean, a recurrent model from a fresh state;
      ``model_error_<k>_per_obs`` the same per observation dimension (O values; their mean is
      ``model_error_<k>``), to see which part of the state the model loses first.
    - ``reward_error``: RMS error of the reward function (or the model's learned reward, one
      step ahead) on the episode's transitions, over the standard deviation of its rewards.
    - ``penalty_executed``: the regulariser's mean penalty per window along the executed episode.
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
        if k == 1 and policy.settings.reward_fn is None and learned_reward is not None:
            result["reward_error"] = _relative_rms(learned_reward, rewards)
    if policy.settings.reward_fn is not None:
        result["reward_error"] = _relative_rms(policy.settings.reward_fn(obs, policy.env_action(actions), next_obs), rewards)
    if policy.regularizer is not None and steps >= policy.regularizer.window:
        windows = steps - policy.regularizer.window + 1
        result["penalty_executed"] = float(policy.regularizer.penalty(obs[None], actions[None])[0]) / windows
    return result


def _relative_rms(predicted: torch.Tensor, actual: torch.Tensor) -> float:
    error = float(((predicted.reshape(-1) - actual) ** 2).mean().sqrt())
    return error / max(float(actual.std()), 1e-8) if len(actual) > 1 else error
