# RegularizedMPC with MPPI planning (rl_zoo3 algorithm "regmpc_mppi"). Not in the paper: model,
# training and penalty settings are those of zoo_configs/regmpc.yml for the same task; the planner
# gets CEM's budget (5 iterations of 500 sequences). planner_kwargs.temperature is on the H-step return's
# scale (about 0.1 of its spread among candidates works well); these are untuned starting points.
#
#   regmpc zoo train --algo regmpc_mppi --env regmpc/CartpoleSwingup-v0 -conf zoo_configs/regmpc_mppi.yml

# For an id without an entry of its own: small enough that 10 000 steps of a small task (Pendulum-v1)
# take minutes on 2 cores, not hours (benchmarks/LOG.md, "The default entry"); the paper's settings are the entries below.
default:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: mppi
  planner_kwargs: {population_size: 100, iterations: 3}
  horizon: 15
  model_epochs: 20

regmpc/CartpoleSwingup-v0:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: mppi
  horizon: 25
  planner_kwargs: {population_size: 500, iterations: 5, temperature: 0.5, noise_std: 0.5}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 500
  reg_weight: 0.001

HalfCheetah-v5:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  planner: mppi
  horizon: 30
  planner_kwargs: {population_size: 500, iterations: 5, temperature: 1.0, noise_std: 0.5}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 100
  reg_weight: 2.0
