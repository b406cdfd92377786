"""The paper's reactor experiment (Boney et al. 2019, Sec. 2 and appendix A; its Figure 1).

PI data under random setpoints -> LSTM model and window DAE -> Scenario II planned 300 steps ahead
open-loop with Adam, without and with the DAE penalty, from the PI strategy run on the learned
model -> both plans and the PI strategy executed on the real plant -> figure and table.
"""

from __future__ import annotations

import functools
import json
import pathlib
import time
from dataclasses import asdict, dataclass

import numpy as np
import torch
from regmpc_envs.reactor_data import collect_pi_data
from regmpc_envs.reactor_pi import MultiloopPI
from regmpc_envs.reactor_plant import BASE_INPUTS, BASE_OUTPUTS, SHUTDOWN_PRESSURE
from regmpc_envs.two_phase_reactor import REWARD_SCALES, SCENARIOS, TARGET_INDICES, TwoPhaseReactorEnv

from regmpc.common.archive import atomic_destination
from regmpc.common.figures import new_figure, save_figure
from regmpc.common.progress import progress_bar
from regmpc.models import DenoisingAutoencoder
from regmpc.models.recurrent import RecurrentDynamics
from regmpc.planning.open_loop import optimize_open_loop

VARIANTS = ("PI strategy", "no regularisation", "DAE regularisation")
OBJECTIVES = ("euclidean", "squared")


@dataclass
class ReactorExperimentConfig:
    """Settings; the paper's where it gives them (0.5 M data steps is 1667 plants x 300 steps)."""

    n_plants: int = 1667
    n_steps: int = 300
    seed: int = 0
    lstm_hidden: int = 80
    lstm_epochs: int = 30
    dae_hidden: tuple[int, ...] = (100, 200, 100, 20, 100, 200, 100)
    dae_window: int = 5
    dae_noise_std: float = 0.03
    dae_epochs: int = 30
    horizon: int = 300
    iterations: int = 10_000
    learning_rate: float = 0.01
    reg_weight: float = 1.0
    history: int = 10
    # "euclidean": the paper's, the Euclidean distance to the targets in the model's scaled units;
    # "squared": squared distance with the environment's reward scales (30 kmol/h, 150 kPa, 16 mol %).
    objective: str = "euclidean"


def steady_history(steps: int) -> tuple[torch.Tensor, torch.Tensor]:
    """The plant at the base case for ``steps`` samples: measurements (1, steps + 1, 10), controls (1, steps, 3)."""
    obs = torch.tensor(BASE_OUTPUTS, dtype=torch.float32).expand(1, steps + 1, -1)
    return obs, torch.tensor(BASE_INPUTS, dtype=torch.float32).expand(1, steps, -1)


@torch.no_grad()
def pi_on_model(model: RecurrentDynamics, history: tuple[torch.Tensor, torch.Tensor], horizon: int) -> torch.Tensor:
    """The PI strategy in closed loop on the learned model: its controls (1, horizon, 3)."""
    controller = MultiloopPI(scenario="production_change")
    history_obs, history_actions = history
    scaled = model.scale_obs(history_obs)
    _, state = model.lstm(torch.cat([scaled[:, :-1], model.scale_act(history_actions)], -1))
    obs = scaled[:, -1]
    measured = model.unscale_obs(obs).double().numpy()
    memory = controller.initial_memory(measured)
    controls = []
    for _ in range(horizon):
        action, memory = controller.act(measured, memory)
        controls.append(action[0])
        obs, state = model.step_scaled(obs, model.scale_act(torch.tensor(action, dtype=torch.float32)), state)
        measured = model.unscale_obs(obs).double().numpy()
    return torch.tensor(np.array(controls), dtype=torch.float32).unsqueeze(0)


def run_on_plant(controls: np.ndarray | None) -> dict[str, np.ndarray]:
    """Scenario II on the real plant: the given controls open-loop, or the PI strategy when None.

    Stops at a shutdown (P >= 3000 kPa); ``controls`` are the ones applied, ``planned`` the whole plan.
    """
    env = TwoPhaseReactorEnv("production_change")
    obs, _ = env.reset(seed=0)
    controller, state = MultiloopPI(env=env), None
    observations, applied = [obs], []
    for step in range(300 if controls is None else len(controls)):
        if controls is None:
            action, state = controller.predict(obs, state)
        else:
            action = controls[step]
        obs, _, terminated, _, _ = env.step(action)
        observations.append(obs)
        applied.append(np.asarray(action, dtype=np.float64))
        if terminated:
            break
    planned = np.array(applied) if controls is None else np.asarray(controls, dtype=np.float64)
    return {"observations": np.array(observations), "controls": np.array(applied), "planned": planned}


def settling_hours(product: np.ndarray, target: float = 130.0, tolerance: float = 1.0) -> float:
    """Hours until F4 enters ``target +- tolerance`` and stays there; inf if it never does."""
    outside = np.flatnonzero(np.abs(product - target) > tolerance)
    if len(outside) == 0:
        return 0.0
    if outside[-1] == len(product) - 1:
        return float("inf")
    return 0.1 * (outside[-1] + 1)


def summarise(real: dict[str, np.ndarray], imagined: np.ndarray) -> dict[str, float]:
    observations, controls = real["observations"], real["controls"]
    length = min(len(observations) - 1, len(imagined))
    gap = observations[1 : length + 1][:, list(TARGET_INDICES)] - imagined[:length][:, list(TARGET_INDICES)]
    moves = np.diff(np.vstack([BASE_INPUTS, controls]), axis=0)
    return {
        "hours_to_F4_within_1": settling_hours(observations[:, 3]),
        "peak_pressure_kPa": float(observations[:, 4].max()),
        "crossed_3000_kPa": bool(observations[:, 4].max() >= SHUTDOWN_PRESSURE),
        "rms_gap_F4": float(np.sqrt(np.mean(gap[:, 0] ** 2))),
        "rms_gap_P": float(np.sqrt(np.mean(gap[:, 1] ** 2))),
        "rms_gap_A": float(np.sqrt(np.mean(gap[:, 2] ** 2))),
        "control_effort": float((moves**2).sum()),
    }


def run_reactor_experiment(config: ReactorExperimentConfig, output: pathlib.Path, progress: bool = True) -> dict:
    if config.objective not in OBJECTIVES:
        raise ValueError(f"Unknown objective {config.objective!r}; choose one of {', '.join(OBJECTIVES)}.")
    torch.manual_seed(config.seed)
    output.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    print(f"1/4 PI data: {config.n_plants} plants x {config.n_steps} steps = {config.n_plants * config.n_steps} transitions")
    steps = functools.partial(progress_bar, desc="PI data", unit="step", enabled=progress)
    data = collect_pi_data(config.n_plants, config.n_steps, seed=config.seed, progress=steps)
    observations = torch.tensor(data["observations"], dtype=torch.float32)
    actions = torch.tensor(data["actions"], dtype=torch.float32)

    print("2/4 models: LSTM dynamics and window DAE")
    model = RecurrentDynamics(10, 3, (config.lstm_hidden,), scaling="derivative")
    model_metrics = model.fit(observations, actions, epochs=config.lstm_epochs, progress=progress)
    with torch.no_grad():
        pairs = torch.cat([model.scale_obs(observations[:, :-1]), model.scale_act(actions)], -1)
    windows = pairs.unfold(1, config.dae_window, 1).permute(0, 1, 3, 2).reshape(-1, config.dae_window, 13)
    dae = DenoisingAutoencoder(10, 3, config.dae_window, config.dae_hidden, config.dae_noise_std)
    dae_metrics = dae.fit(windows, epochs=config.dae_epochs, progress=progress, fit_normalizer=False)
    print(f"   LSTM one-step val MSE {model_metrics['val_mse']:.4g} (scaled); DAE loss {dae_metrics['loss']:.4g}")

    print(f"3/4 planning Scenario II {config.horizon} steps ahead: {config.iterations} Adam iterations, both variants at once")
    history = steady_history(config.history)
    pi_controls = pi_on_model(model, history, config.horizon)
    initial = model.scale_act(pi_controls).repeat(2, 1, 1)
    targets = torch.tensor(SCENARIOS["production_change"].targets, dtype=torch.float32)
    index = list(TARGET_INDICES)
    scales = model.obs_scale[index] if config.objective == "euclidean" else torch.tensor(REWARD_SCALES)
    weights = torch.tensor([0.0, config.reg_weight])
    low, high = model.scale_act(torch.zeros(3)), model.scale_act(torch.full((3,), 100.0))

    def cost_fn(plan: torch.Tensor):
        controls = model.unscale_act(plan)
        imagined = model.rollout(history[0].expand(len(plan), -1, -1), history[1].expand(len(plan), -1, -1), controls)
        squared = (((imagined[..., index] - targets) / scales) ** 2).sum(-1)
        # The small constant keeps the Euclidean distance's gradient finite at the target.
        distance = (squared + 1e-6).sqrt().mean(-1) if config.objective == "euclidean" else squared.mean(-1)
        before = torch.cat(
            [model.scale_obs(history[0][:, -1:]).expand(len(plan), -1, -1), model.scale_obs(imagined[:, :-1])], 1
        )
        penalty = dae.penalty(before, plan) / (config.horizon - config.dae_window + 1)
        return distance + weights * penalty, {"imagined": imagined, "distance": distance, "penalty": penalty}

    plans, result = optimize_open_loop(cost_fn, initial, low, high, config.iterations, config.learning_rate, progress)
    imagined = result["info"]["imagined"].numpy()
    controls = model.unscale_act(plans).numpy()
    with torch.no_grad():
        pi_imagined = model.rollout(*history, pi_controls)[0].numpy()

    print("4/4 executing on the real plant")
    runs = {VARIANTS[0]: run_on_plant(None), VARIANTS[1]: run_on_plant(controls[0]), VARIANTS[2]: run_on_plant(controls[1])}
    imagination = {VARIANTS[0]: pi_imagined, VARIANTS[1]: imagined[0], VARIANTS[2]: imagined[1]}
    table = {name: summarise(runs[name], imagination[name]) for name in VARIANTS}
    figure = plot_figure1(runs, imagination, output / "reactor_figure1.png")
    summary = {
        "config": asdict(config),
        "model": model_metrics,
        "dae": dae_metrics,
        "planned_cost": result["cost"].tolist(),
        "table": table,
        "seconds": time.perf_counter() - started,
    }
    with atomic_destination(output / "reactor_results.json") as temporary:
        temporary.write_text(json.dumps(summary, indent=2))
    markdown = format_table(table)
    with atomic_destination(output / "reactor_table.md") as temporary:
        temporary.write_text(markdown + "\n")
    print(markdown)
    print(f"wrote {figure}, {output / 'reactor_table.md'} and {output / 'reactor_results.json'} in {summary['seconds']:.0f} s")
    return summary


def format_table(table: dict[str, dict[str, float]]) -> str:
    lines = [
        "| strategy | h to F4 within 1 of 130 | peak P (kPa) | crossed 3000 kPa "
        "| RMS gap F4 | RMS gap P | RMS gap A | control effort |",
        "|---|---:|---:|---|---:|---:|---:|---:|",
    ]
    for name, row in table.items():
        lines.append(
            f"| {name} | {row['hours_to_F4_within_1']:.1f} | {row['peak_pressure_kPa']:.0f} "
            f"| {'yes' if row['crossed_3000_kPa'] else 'no'} "
            f"| {row['rms_gap_F4']:.2f} | {row['rms_gap_P']:.1f} | {row['rms_gap_A']:.2f} | {row['control_effort']:.0f} |"
        )
    return "\n".join(lines)


def plot_figure1(runs: dict, imagination: dict, path: pathlib.Path) -> pathlib.Path:
    """Three columns (PI, no regularisation, DAE): F4, P and A (imagined vs real, targets dashed) and valves."""

    figure, axes = new_figure(4, 3, (13.0, 10.0))
    targets = SCENARIOS["production_change"].targets
    assert targets is not None
    labels = [("F4 (kmol/h)", 3, targets[0]), ("P (kPa)", 4, targets[1]), ("A in purge (mol %)", 6, targets[2])]
    for column, name in enumerate(VARIANTS):
        real, imagined = runs[name], imagination[name]
        hours = 0.1 * np.arange(len(real["observations"]))
        for row, (label, index, target) in enumerate(labels):
            axis = axes[row, column]
            axis.plot(hours, real["observations"][:, index], label="real plant")
            axis.plot(0.1 * np.arange(1, len(imagined) + 1), imagined[:, index], label="imagined (model)", alpha=0.8)
            axis.axhline(target, linestyle="--", color="k", linewidth=0.8)
            if index == 4:
                axis.axhline(SHUTDOWN_PRESSURE, color="r", linewidth=0.8)
            axis.set_ylabel(label)
        for valve, valve_name in enumerate(("feed 1", "feed 2", "purge")):
            axes[3, column].plot(0.1 * np.arange(len(real["planned"])), real["planned"][:, valve], label=valve_name)
        if len(real["controls"]) < len(real["planned"]):
            shutdown = 0.1 * len(real["controls"])
            for axis in axes[:, column]:
                axis.axvline(shutdown, color="r", linestyle=":", linewidth=1.0)
            axes[0, column].set_title(f"{name} (shutdown at {shutdown:.1f} h)")
        axes[3, column].set_ylabel("planned valve command (%)" if column else "valve command (%)")
        axes[3, column].set_xlabel("time (h)")
        if not axes[0, column].get_title():
            axes[0, column].set_title(name)
    axes[0, 0].legend(fontsize=8)
    axes[3, 0].legend(fontsize=8)
    return save_figure(figure, path)
