"""Does MPC push the object on regmpc/Pusher7DoF with a perfect model? (issue 11)

No learned Pusher agent pushes the object: each rests its fingertip on top of the cylinder and ends
near -100, about -87 of it the object's unchanged distance to the goal (benchmarks/LOG.md, "No Pusher
agent pushes the object"). This asks whether the planning problem itself, at PETS's 25-step horizon
and on the task's reward, has a pushing answer: regmpc's own CEM planner (PETS's 500 / 50 x 5)
optimises action sequences scored on the true simulator (``mujoco.rollout`` from the environment's
exact state, each action held for the environment's 4 physics steps), and the first action of each
plan is executed in the environment, as RegularizedMPC does on its learned model.

The score is the environment's own reward function (``Pusher7DoFEnv.torch_reward``) on the
fingertip and object positions after each step, read by two position sensors added to a copy of
the task's MuJoCo model (the copy simulates exactly as the task's model; sensors add no state).

On v0 (PETS's XML) the object cannot be pushed (benchmarks/probes/pusher_object_contact.py); v1 is the
default task.

    python benchmarks/probes/pusher_oracle_mpc.py --json benchmarks/results/pusher_oracle_mpc/v1_cem_500x5_h25_seed0.json
"""

from __future__ import annotations

import argparse
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
import torch
from mujoco import rollout
from regmpc_envs import asset_path
from regmpc_envs.pets_tasks import PUSHER_GOAL, Pusher7DoFEnv

import regmpc  # noqa: F401  (registers the environments)
from regmpc.bench.oracle import STATE_SPEC, oracle_parser, play, run_and_write

TIP_AND_OBJECT = slice(14, 20)  # where the observation holds the fingertip's and the object's positions


def model_with_position_sensors(asset: str) -> mujoco.MjModel:
    """The model in the XML ``asset`` with ``framepos`` sensors on the bodies ``tips_arm`` and
    ``object`` (their frame origins, which is what the observation's ``get_body_com`` reads)."""
    spec = mujoco.MjSpec.from_file(asset_path(asset))
    for body in ("tips_arm", "object"):
        spec.add_sensor(type=mujoco.mjtSensor.mjSENS_FRAMEPOS, objtype=mujoco.mjtObj.mjOBJ_XBODY, objname=body)
    return spec.compile()


def object_contacts(env: gym.Env) -> list[dict[str, Any]]:
    """The environment's current contacts that involve the object: the other geom's body, the
    penetration (m, negative inside) and the contact normal (world frame)."""
    model, data = env.unwrapped.model, env.unwrapped.data  # type: ignore[attr-defined]
    object_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    found = []
    for contact in data.contact[: data.ncon]:
        bodies = [int(model.geom_bodyid[geom]) for geom in (contact.geom1, contact.geom2)]
        if object_body in bodies:
            other = bodies[1] if bodies[0] == object_body else bodies[0]
            normal = contact.frame[:3].tolist()
            found.append({"with": model.body(other).name, "distance_m": float(contact.dist), "normal": normal})
    return found


class SimulatorObjective:
    """Pusher's return of candidate action sequences, rolled out on the true MuJoCo model.

    :param env: a Pusher7DoF environment (its unwrapped model and data are read, never stepped).
    :param threads: MuJoCo rollout threads.
    """

    def __init__(self, env: gym.Env, threads: int = 1) -> None:
        self.env_model = env.unwrapped.model  # type: ignore[attr-defined]
        self.data = env.unwrapped.data  # type: ignore[attr-defined]
        self.frame_skip = int(env.unwrapped.frame_skip)  # type: ignore[attr-defined]
        self.model = model_with_position_sensors(env.unwrapped.asset)  # type: ignore[attr-defined]
        self.thread_data = [mujoco.MjData(self.model) for _ in range(threads)]
        self.state = np.empty(mujoco.mj_stateSize(self.env_model, STATE_SPEC))
        self.obs_dim = int(env.observation_space.shape[0])  # type: ignore[index]

    def __call__(self, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]:
        """:param actions: (1, N, H, 7) in [-2, 2] (Pusher's control range). :return: returns (1, N)."""
        mujoco.mj_getState(self.env_model, self.data, self.state, STATE_SPEC)
        sequences = actions[0].double().numpy()
        n, horizon, _ = sequences.shape
        controls = np.repeat(sequences, self.frame_skip, axis=1)
        _, sensors = rollout.rollout(self.model, self.thread_data, self.state[None], controls)
        positions = sensors[:, self.frame_skip - 1 :: self.frame_skip]  # (N, H, 6): tip, object after each step
        next_obs = torch.zeros(n, horizon, self.obs_dim, dtype=torch.float64)
        next_obs[..., TIP_AND_OBJECT] = torch.as_tensor(positions)
        rewards = Pusher7DoFEnv.torch_reward(next_obs, torch.as_tensor(sequences), next_obs)
        return rewards.sum(-1).float()[None], {}


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Play one episode (150 steps, or ``args.steps``) with MPC on the simulator objective; the result
    (and, every 10 steps, the result so far) is written to ``args.json``."""
    env = gym.make(args.task)
    obs, _ = env.reset(seed=args.seed)
    object_start, goal = obs[17:20].copy(), np.asarray(PUSHER_GOAL)

    def record(planned_from: np.ndarray, obs: np.ndarray, info: dict[str, Any], plan: torch.Tensor) -> dict[str, Any]:
        tip, obj = obs[14:17], obs[17:20]
        return {
            "tip_object_l1_m": float(np.abs(obj - tip).sum()),
            "object_goal_l1_m": float(np.abs(obj - goal).sum()),
            "object_moved_m": float(np.linalg.norm(obj[:2] - object_start[:2])),
            "tip_minus_object_m": (tip - obj).tolist(),
            "object_contacts": object_contacts(env),
        }

    def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
        return {"object_moved_m": rows[-1]["object_moved_m"], "final_object_goal_l1_m": rows[-1]["object_goal_l1_m"]}

    def progress(so_far: dict[str, Any]) -> str:
        last = so_far["rows"][-1]
        return (
            f", tip-object {last['tip_object_l1_m']:.3f} m, object-goal {last['object_goal_l1_m']:.3f} m, "
            f"object moved {last['object_moved_m']:.3f} m"
        )

    objective = SimulatorObjective(env, threads=args.threads)
    bound = torch.as_tensor(env.action_space.high, dtype=torch.float32)  # type: ignore[attr-defined]
    return play(args, env, obs, objective, bound, record, summarise, progress)


def main() -> None:
    parser = oracle_parser(
        __doc__.split("\n\n")[0],
        steps=150,
        steps_help="environment steps to play (Pusher's episode: 150)",
        horizon=25,
        horizon_help="planning horizon (PETS's Pusher: 25)",
    )
    parser.add_argument("--task", default="regmpc/Pusher7DoF-v1", choices=["regmpc/Pusher7DoF-v0", "regmpc/Pusher7DoF-v1"])
    run_and_write(parser.parse_args(), run)


if __name__ == "__main__":
    main()
