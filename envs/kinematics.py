"""Forward kinematics in torch from a compiled MuJoCo model, for planners' reward functions.

Planners need end-effector positions of imagined joint angles, batched and differentiable; the
constants come from the same compiled model the environment simulates, so the two agree exactly.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
import torch


def _skew(axis: np.ndarray) -> np.ndarray:
    x, y, z = axis
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def site_position_fn(model: mujoco.MjModel, site_name: str) -> Callable[[torch.Tensor], torch.Tensor]:
    """``f(qpos (..., nq)) -> world position (..., 3)`` of ``site_name``, for chains of hinge joints.

    :raises ValueError: when the chain holds a joint other than a hinge.
    """
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site_name)
    if site < 0:
        raise ValueError(f"No site named {site_name!r} in the model.")
    chain = []
    body = int(model.site_bodyid[site])
    while body != 0:
        chain.append(body)
        body = int(model.body_parentid[body])
    links = []
    for body in reversed(chain):
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, model.body_quat[body])
        joints = []
        for joint in range(model.body_jntadr[body], model.body_jntadr[body] + model.body_jntnum[body]):
            if model.jnt_type[joint] != mujoco.mjtJoint.mjJNT_HINGE:
                raise ValueError(f"site_position_fn handles hinge joints only; joint {joint} is not one.")
            skew = _skew(model.jnt_axis[joint])
            joints.append((int(model.jnt_qposadr[joint]), skew, skew @ skew, model.jnt_pos[joint].copy()))
        links.append((model.body_pos[body].copy(), rotation.reshape(3, 3), joints))
    site_offset = model.site_pos[site].copy()

    def position(qpos: torch.Tensor) -> torch.Tensor:
        def constant(array: np.ndarray) -> torch.Tensor:
            return torch.as_tensor(array, dtype=qpos.dtype, device=qpos.device)

        batch = qpos.shape[:-1]
        frame = torch.eye(3, dtype=qpos.dtype, device=qpos.device).expand(*batch, 3, 3)
        origin = torch.zeros(*batch, 3, dtype=qpos.dtype, device=qpos.device)
        for offset, body_rotation, joints in links:
            origin = origin + (frame @ constant(offset)[:, None])[..., 0]
            frame = frame @ constant(body_rotation)
            for address, skew, skew_squared, anchor in joints:
                angle = qpos[..., address, None, None]
                turn = torch.eye(3, dtype=qpos.dtype, device=qpos.device) + torch.sin(angle) * constant(skew)
                turn = turn + (1 - torch.cos(angle)) * constant(skew_squared)
                pivot = origin + (frame @ constant(anchor)[:, None])[..., 0]
                frame = frame @ turn
                origin = pivot - (frame @ constant(anchor)[:, None])[..., 0]
        return origin + (frame @ constant(site_offset)[:, None])[..., 0]

    return position
