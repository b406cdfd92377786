"""Can the arm push regmpc/Pusher7DoF-v0's object? Its contact force at a given object mass (issue 11).

The PETS XML gives the cylinder density 1e-5 (mass 1.3e-8 kg). MuJoCo sizes each contact's
regulariser ``efc_R`` from the bodies' ``body_invweight0``, so a contact on so light a body carries
almost no force. This finds an arm pose whose palm overlaps the object horizontally (random joint
angles, the first hit), then for each object mass (v0's, v1's and the ``--masses``) prints the
arm-object contact's ``efc_R`` and force and how far the object moves in 20 physics steps (0.2 s)
with zero torques.

    python benchmarks/probes/pusher_object_contact.py [--masses 0.01 0.1] [--seed 1]
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import mujoco
import numpy as np

import regmpc  # noqa: F401  (registers the environments)


def overlapping_pose(model: mujoco.MjModel, data: mujoco.MjData, rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """Arm joint angles at which the palm overlaps the object by more than 2 cm along a horizontal normal.

    :return: the whole qpos and the index of that contact in ``data.contact``.
    """
    object_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    start, low, high = data.qpos.copy(), model.jnt_range[:7, 0], model.jnt_range[:7, 1]
    for _ in range(1_000_000):
        data.qpos[:] = start
        data.qpos[:7] = rng.uniform(low, high)
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        for index, contact in enumerate(data.contact[: data.ncon]):
            bodies = {int(model.geom_bodyid[contact.geom1]), int(model.geom_bodyid[contact.geom2])}
            arm_on_object = object_body in bodies and 0 not in bodies
            if arm_on_object and abs(contact.frame[2]) < 0.3 and contact.dist < -0.02:
                return data.qpos.copy(), index
    raise RuntimeError("no overlapping pose found in 1 000 000 draws")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--masses", type=float, nargs="*", default=[0.01, 0.1], help="object masses (kg) beside the XML's")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    env = gym.make("regmpc/Pusher7DoF-v0")
    env.reset(seed=0)
    model, data = env.unwrapped.model, env.unwrapped.data  # type: ignore[attr-defined]
    object_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    qpos, index = overlapping_pose(model, data, np.random.default_rng(args.seed))
    contact = data.contact[index]
    print(f"MuJoCo {mujoco.__version__}; pose: overlap {-contact.dist * 100:.1f} cm, normal {np.round(contact.frame[:3], 2)}")
    v1_model = gym.make("regmpc/Pusher7DoF-v1").unwrapped.model  # type: ignore[attr-defined]
    v1_mass = float(v1_model.body_mass[v1_model.body("object").id])
    for mass in [float(model.body_mass[object_body]), v1_mass, *args.masses]:
        model.body_mass[object_body] = mass
        mujoco.mj_setConst(model, data)  # recomputes body_invweight0 from the new mass
        data.qpos[:], data.qvel[:] = qpos, 0.0
        mujoco.mj_forward(model, data)
        row = data.contact[index].efc_address
        regulariser, force = float(data.efc_R[row]), float(data.efc_force[row])
        start = data.qpos[-4:-2].copy()
        for _ in range(20):
            data.ctrl[:] = 0.0
            mujoco.mj_step(model, data)
        moved = float(np.linalg.norm(data.qpos[-4:-2] - start))
        print(
            f"object mass {mass:.3g} kg: body_invweight0 {model.body_invweight0[object_body, 0]:.3g}, "
            f"contact efc_R {regulariser:.3g}, force {force:.3g} N -> object moved {moved * 100:.3g} cm in 0.2 s"
        )


if __name__ == "__main__":
    main()
