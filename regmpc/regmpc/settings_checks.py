"""The agent's training settings checked for type and range, SB3-style, before anything is made."""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.noise import ActionNoise

from regmpc.common.checks import LIMITS, check_integer, check_number, is_integer


def check_training_settings(
    learning_rate: Any,
    buffer_size: Any,
    batch_size: Any,
    learning_starts: Any,
    model_epochs: Any,
    regularizer_epochs: Any,
    fit_samples: Any,
    reg_weight_warmup: Any,
    reg_weight_fade: Any,
    model_val_fraction: Any,
    action_noise: Any,
    replay_buffer_kwargs: Any,
    stats_window_size: Any,
    tensorboard_log: Any,
    verbose: Any,
    seed: Any,
) -> None:
    """:raises ValueError: a training setting of the wrong type or out of range, naming the accepted range."""
    check_integer("model_epochs", model_epochs)
    if regularizer_epochs is not None:
        check_integer("regularizer_epochs (None: model_epochs)", regularizer_epochs, *LIMITS["regularizer_epochs"])
    if fit_samples is not None:
        check_integer("fit_samples (None: no bound)", fit_samples, *LIMITS["fit_samples"])
    check_integer("reg_weight_warmup", reg_weight_warmup, *LIMITS["reg_weight_warmup"])
    if reg_weight_fade is not None:
        check_fade(reg_weight_fade)
    if not (isinstance(model_val_fraction, int | float) and 0 <= model_val_fraction < 1):
        raise ValueError(f"model_val_fraction must be in [0, 1), got {model_val_fraction!r}.")
    check_integer("buffer_size", buffer_size)
    check_integer("batch_size", batch_size)
    if not callable(learning_rate):
        check_number("learning_rate (or a schedule)", learning_rate, low=0, strict=True)
    if learning_starts is not None:
        check_integer("learning_starts", learning_starts)
    check_integer("stats_window_size", stats_window_size, 1)
    check_integer("verbose", verbose, 0)
    if seed is not None:
        check_integer("seed", seed, 0, 2**32 - 1)
    if action_noise is not None and not isinstance(action_noise, ActionNoise):
        raise ValueError(
            f"action_noise must be an SB3 ActionNoise (e.g. NormalActionNoise) or None, got {action_noise!r:.100}."
        )
    if tensorboard_log is not None and not isinstance(tensorboard_log, str):
        raise ValueError(f"tensorboard_log must be a folder path (a string) or None, got {tensorboard_log!r:.100}.")
    if replay_buffer_kwargs is not None and (
        not isinstance(replay_buffer_kwargs, dict)
        or set(replay_buffer_kwargs) - {"handle_timeout_termination"}
        or not all(isinstance(value, bool) for value in replay_buffer_kwargs.values())
    ):
        raise ValueError(
            f"replay_buffer_kwargs takes handle_timeout_termination (true or false) only, got {replay_buffer_kwargs!r:.100}."
        )


def checked_train_freq(train_freq: Any, n_envs: int = 1) -> tuple[int, str]:
    """``train_freq`` (an int n, or ``(n, "step")`` / ``(n, "episode")``, a list as YAML writes it) as SB3's tuple.

    :raises ValueError: another form, n not a positive integer, or episodes with several environments (SB3
        counts episodes of one environment only).
    """
    accepted = 'an integer n >= 1 (steps) or (n, "step") / (n, "episode")'
    if isinstance(train_freq, list | tuple):
        if len(train_freq) != 2 or train_freq[1] not in ("step", "episode"):
            raise ValueError(f"train_freq must be {accepted}, got {train_freq!r:.100}.")
        frequency, unit = train_freq
    else:
        frequency, unit = train_freq, "step"
    check_integer("train_freq's n", frequency, 1)
    if unit == "episode" and n_envs > 1:
        raise ValueError(
            f"train_freq {tuple(train_freq)!r} counts episodes, which SB3 does with one environment only; with "
            f'{n_envs} environments give it in steps, (n, "step").'
        )
    return int(frequency), unit


def check_fade(reg_weight_fade: Any) -> tuple[int, int]:
    """``reg_weight_fade`` as (first, last) fits.

    :raises ValueError: not two integers in ``LIMITS["reg_weight_fade"]`` with the first below the second.
    """
    low, high = LIMITS["reg_weight_fade"]
    pair = tuple(reg_weight_fade) if isinstance(reg_weight_fade, list | tuple) else ()
    if len(pair) != 2 or not all(is_integer(fit) and low <= fit <= high for fit in pair) or pair[0] >= pair[1]:
        raise ValueError(
            f"reg_weight_fade must be None or (first, last): two fits, integers in [{low}, {high}] with first < last "
            f"(the penalty weight falls from reg_weight after the first to 0 at the last), got {reg_weight_fade!r:.100}."
        )
    return int(pair[0]), int(pair[1])
