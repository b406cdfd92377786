# RegularizedMPC with iCEM planning (rl_zoo3 algorithm "regmpc_icem", Pinneri et al. 2020). Model,
# training and penalty settings are those of zoo_configs/regmpc.yml for the same task; the planner
# uses iCEM's own settings (10 elites, decay 1.25, 30 % of elites kept, 3 iterations) with a first
# population of 300: about 750 sequences per action against CEM's 2500.
#
#   regmpc zoo train --algo regmpc_icem --env HalfCheetah-v5 -conf zoo_configs/regmpc_icem.yml

# For an id without an entry of its own: small enough that 10 000 steps of a small task (Pendulum-v1)
# take minutes on 2 cores, not hours (benchmarks/LOG.md, "The default entry"); the paper's settings are the entries below.
default:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: icem
  planner_kwargs: {population_size: 100, n_elites: 10, iterations: 3}
  horizon: 15
  model_epochs: 20

regmpc/CartpoleSwingup-v0:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: icem
  horizon: 25
  planner_kwargs: {population_size: 300, n_elites: 10, iterations: 3, beta: 2.0, decay: 1.25, keep_elites: 0.3}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 500
  reg_weight: 0.001

HalfCheetah-v5:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  planner: icem
  horizon: 30
  planner_kwargs: {population_size: 300, n_elites: 10, iterations: 3, beta: 2.0, decay: 1.25, keep_elites: 0.3}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 100
  reg_weight: 2.0
