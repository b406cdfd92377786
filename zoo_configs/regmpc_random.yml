# RegularizedMPC with random shooting (rl_zoo3 algorithm "regmpc_random"): the MB-MPC baseline of
# Nagabandi et al. 2018 that the paper compares against, here optionally with the DAE penalty.
# Model, training and penalty settings are those of zoo_configs/regmpc.yml for the same task; the
# population matches CEM's sequence budget per action (5 iterations x 500 = 2500).
#
#   regmpc zoo train --algo regmpc_random --env HalfCheetah-v5 -conf zoo_configs/regmpc_random.yml

default:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: random

regmpc/CartpoleSwingup-v0:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: random
  horizon: 25
  planner_kwargs: {population_size: 2000}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 500
  reg_weight: 0.001

HalfCheetah-v5:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  planner: random
  horizon: 30
  planner_kwargs: {population_size: 2500}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 100
  reg_weight: 2.0
