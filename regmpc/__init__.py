"""regmpc: model-based RL with DAE-regularised trajectory optimisation, for Stable-Baselines3.

Importing it registers the project's Gymnasium environments.
"""

import regmpc_envs

from regmpc.pets import PETS
from regmpc.policies import MlpPolicy, MPCPolicy
from regmpc.regmpc import RegularizedMPC, __version__

regmpc_envs.register_envs()

__all__ = ["PETS", "MPCPolicy", "MlpPolicy", "RegularizedMPC", "__version__"]
