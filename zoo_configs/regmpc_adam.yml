# RegularizedMPC with gradient-based (Adam) planning (rl_zoo3 algorithm "regmpc_adam"): the paper's
# Table 3 settings; "Adam LR" -> planner_lr, on actions scaled to [-1, 1]. Reacher and Pusher start
# from 2 and 5 CEM iterations (cem_init_iterations), as the paper does.
#
#   regmpc zoo train --algo regmpc_adam --env HalfCheetah-v5 -conf zoo_configs/regmpc_adam.yml

default:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: adam

regmpc/CartpoleSwingup-v0:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: adam
  horizon: 25
  planner_iterations: 10
  planner_lr: 0.001
  model_epochs: 500
  reg_weight: 0.001
  dae_noise_std: 0.2

regmpc/Reacher7DoF-v0:
  n_timesteps: !!float 1.5e4
  policy: MlpPolicy
  planner: adam
  horizon: 25
  planner_iterations: 5
  planner_lr: 1.0
  cem_init_iterations: 2
  population_size: 400
  n_elites: 40
  model_epochs: 300
  reg_weight: 0.01
  dae_noise_std: 0.1

regmpc/Pusher7DoF-v0:
  n_timesteps: !!float 1.5e4
  policy: MlpPolicy
  planner: adam
  horizon: 25
  planner_iterations: 5
  planner_lr: 1.0
  cem_init_iterations: 5
  population_size: 500
  n_elites: 50
  model_epochs: 300
  reg_weight: 0.01
  dae_noise_std: 0.1

HalfCheetah-v5:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  planner: adam
  horizon: 30
  planner_iterations: 10
  planner_lr: 0.1
  model_epochs: 200
  reg_weight: 1.0
  dae_noise_std: 0.2

regmpc/AntGear30-v5:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  planner: adam
  horizon: 35
  planner_iterations: 10
  planner_lr: 0.075
  model_epochs: 1000
  reg_weight: 0.03
  dae_noise_std: 0.4

regmpc/TwoPhaseReactor-v0:
  n_timesteps: !!float 3e3
  policy: MlpPolicy
  planner: adam
  horizon: 30
  planner_iterations: 10
  planner_lr: 0.1
  model_epochs: 50
  reg_weight: 0.1
  dae_noise_std: 0.1
