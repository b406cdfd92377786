# RegularizedMPC with random shooting (rl_zoo3 algorithm "regmpc_random"): the MB-MPC baseline of
# Nagabandi et al. 2018 that the paper compares against, here optionally with the DAE penalty.
# Model, training and penalty settings are those of zoo_configs/regmpc.yml for the same task; the
# population matches CEM's sequence budget per action (5 iterations x 500 = 2500).
#
#   regmpc zoo train --algo regmpc_random --env HalfCheetah-v5 -conf zoo_configs/regmpc_random.yml

# For an id without an entry of its own: small enough that 10 000 steps of a small task (Pendulum-v1)
# take minutes on 2 cores, not hours (benchmarks/LOG.md, "The default entry"); the paper's settings are the entries below.
default:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: random
  planner_kwargs: {population_size: 300}
  horizon: 15
  model_epochs: 20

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
