# RegularizedMPC with gradient-based (Adam) planning (rl_zoo3 algorithm "regmpc_adam"): the paper's
# Table 3 settings; "Adam LR" -> planner_kwargs.learning_rate, on actions scaled to [-1, 1]. Reacher and
# Pusher start from 2 and 5 CEM iterations (planner_kwargs.cem_init_iterations, that CEM's sizes in
# cem_kwargs), as the paper does.
#
#   regmpc zoo train --algo regmpc_adam --env HalfCheetah-v5 -conf zoo_configs/regmpc_adam.yml

# For an id without an entry of its own: small enough that 10 000 steps of a small task (Pendulum-v1)
# take minutes on 2 cores, not hours (benchmarks/LOG.md, "The default entry"); the paper's settings are the entries below.
default:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: adam
  planner_kwargs: {iterations: 5, n_restarts: 3}
  horizon: 15
  model_epochs: 20

# Cartpole's learning rate is 0.1 where Table 3 has 0.001: Adam moves an action by about its learning rate
# per iteration, so 10 iterations at 0.001 barely move the plan and no seed swung up in 50 episodes; at
# 0.1 all three did (benchmarks/grids/cartpole_adam.yml, BENCHMARKS.md "The PETS tasks").
regmpc/CartpoleSwingup-v0:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: adam
  horizon: 25
  planner_kwargs: {iterations: 10, learning_rate: 0.1}
  regularizer_kwargs: {noise_std: 0.2}
  model_epochs: 500
  reg_weight: 0.001

regmpc/Reacher7DoF-v0:
  n_timesteps: !!float 1.5e4
  policy: MlpPolicy
  planner: adam
  horizon: 25
  planner_kwargs: {cem_kwargs: {population_size: 400, n_elites: 40}, iterations: 5, learning_rate: 1.0, cem_init_iterations: 2}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 300
  reg_weight: 0.01

regmpc/Pusher7DoF-v1: &pusher7dof
  n_timesteps: !!float 1.5e4
  policy: MlpPolicy
  planner: adam
  horizon: 25
  planner_kwargs: {cem_kwargs: {population_size: 500, n_elites: 50}, iterations: 5, learning_rate: 1.0, cem_init_iterations: 5}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 300
  reg_weight: 0.01

regmpc/Pusher7DoF-v0: *pusher7dof  # PETS's XML, whose object cannot be pushed (the committed v0 results)

# HalfCheetah-v5 plans on PETS's ensemble (5 networks, one particle each, TS-infinity) where the paper
# has one network, 15 steps ahead where the paper plans 30, on a shaped reward: the ensemble with the
# DAE learned faster than one network at 3 seeds (episodes 1-10 1047 against 738 at horizon 30), at
# horizon 15 faster again at two thirds of the wall clock (episodes 8-10 188, 4980, 2800 against 713,
# 2699, 1476), and its seed 0's planned flips onto the back (plans rearing up at the horizon's end) are
# gone with the planning reward less 20 per radian of tilt beyond 1 rad that a step adds (episodes 8-10
# 3519, 5098, 3637; the environment's reward is what the run reports). The same planner without the DAE
# still exploits the model (benchmarks/grids/halfcheetah_ablation.yml, benchmarks/LOG.md). Planning costs
# about 4x the one network's at the same horizon.
HalfCheetah-v5:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  planner: adam
  horizon: 15
  planner_kwargs: {iterations: 10, learning_rate: 0.1}
  regularizer_kwargs: {noise_std: 0.2}
  model_epochs: 200
  reg_weight: 1.0
  dynamics_kwargs: {ensemble_size: 5}
  n_particles: 5
  propagation: ts_inf
  reward_fn: HalfCheetah-v5/upright-shaped
  planning_compile: true  # about 1.7x faster planning steps after a compilation of tens of seconds (BENCHMARKS.md)

regmpc/HalfCheetahDisplacement-v5:  # the paper's HalfCheetah settings (one network); the observation adds the step's displacement, so the reward is exact
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  planner: adam
  horizon: 30
  planner_kwargs: {iterations: 10, learning_rate: 0.1}
  regularizer_kwargs: {noise_std: 0.2}
  model_epochs: 200
  reg_weight: 1.0

regmpc/AntGear30-v5:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  planner: adam
  horizon: 35
  planner_kwargs: {iterations: 10, learning_rate: 0.075}
  regularizer_kwargs: {noise_std: 0.4}
  model_epochs: 1000
  reg_weight: 0.03

regmpc/TwoPhaseReactor-v0:
  n_timesteps: !!float 3e3
  policy: MlpPolicy
  planner: adam
  horizon: 30
  planner_kwargs: {iterations: 10, learning_rate: 0.1}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 50
  reg_weight: 0.1
