# RegularizedMPC with CEM planning (rl_zoo3 algorithm "regmpc"): the paper's Table 3 settings.
# Boney et al. 2019: "Optim Iters" -> planner_kwargs.iterations, "Epochs" -> model_epochs (passes over
# all data after every episode), alpha -> reg_weight, "DAE noise sigma" -> regularizer_kwargs.noise_std; horizons
# from Table 5; CEM population / elites from PETS (Chua et al. 2018). n_timesteps = the PETS
# episode budget. On 2 CPU cores the paper's epoch counts make each fit take minutes once the
# buffer is large: lower model_epochs (or -params model_epochs:20) for a quick look.
#
#   regmpc zoo train --algo regmpc --env regmpc/CartpoleSwingup-v0 -conf zoo_configs/regmpc.yml

# For an id without an entry of its own: small enough that 10 000 steps of a small task (Pendulum-v1)
# take minutes on 2 cores, not hours (benchmarks/LOG.md, "The default entry"); the paper's settings are the entries below.
default:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: cem
  planner_kwargs: {population_size: 100, n_elites: 10, iterations: 3}
  horizon: 15
  model_epochs: 20

regmpc/CartpoleSwingup-v0:   # 50 episodes of 200 steps
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner: cem
  horizon: 25
  planner_kwargs: {population_size: 400, n_elites: 40, iterations: 5}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 500
  reg_weight: 0.001

regmpc/Reacher7DoF-v0:       # 100 episodes of 150 steps
  n_timesteps: !!float 1.5e4
  policy: MlpPolicy
  planner: cem
  horizon: 25
  planner_kwargs: {population_size: 400, n_elites: 40, iterations: 5}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 500
  reg_weight: 0.01

regmpc/Pusher7DoF-v1: &pusher7dof  # 100 episodes of 150 steps
  n_timesteps: !!float 1.5e4
  policy: MlpPolicy
  planner: cem
  horizon: 25
  planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 500
  reg_weight: 0.01

regmpc/Pusher7DoF-v0: *pusher7dof  # PETS's XML, whose object cannot be pushed (the committed v0 results)

# HalfCheetah-v5 plans on what the shipped Adam config plans on (zoo_configs/regmpc_adam.yml): PETS's ensemble
# of 5 with 5 TS-infinity particles, 15 steps ahead, the shaped planning reward, 200 epochs, DAE noise 0.2; the
# population cut to 200 x 20 elites so a step costs what the paper's 500 x 1 network x 30 steps did. Alpha is a
# quarter of Adam's: CEM picks 20 of 200 far-spread candidates by the regularised score, a stronger pull to the
# data than Adam's local steps, and at Adam's alpha 1 the DAE held CEM back (episodes 8-10 at seeds 0-2: 1832
# against 2900 without the DAE; at 0.25: 3005, 3554 and 2854). The paper's Table 3 row (500/50 x 5, horizon 30,
# one network, 100 epochs, alpha 2.0, noise 0.1) learned 250 (benchmarks/grids/halfcheetah_cem_ablation.yml,
# cem_dae_alpha0.25; BENCHMARKS.md).
HalfCheetah-v5:              # 300 episodes of 1000 steps
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  planner: cem
  horizon: 15
  planner_kwargs: {population_size: 200, n_elites: 20, iterations: 5}
  regularizer_kwargs: {noise_std: 0.2}
  model_epochs: 200
  reg_weight: 0.25
  dynamics_kwargs: {ensemble_size: 5}
  n_particles: 5
  propagation: ts_inf
  reward_fn: HalfCheetah-v5/upright-shaped

regmpc/HalfCheetahDisplacement-v5:  # the paper's Table 3 HalfCheetah row; the observation adds the step's displacement, so the reward is exact
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  planner: cem
  horizon: 30
  planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5}
  regularizer_kwargs: {noise_std: 0.1}
  model_epochs: 100
  reg_weight: 2.0

regmpc/AntGear30-v5:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  planner: cem
  horizon: 35
  planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5}
  regularizer_kwargs: {noise_std: 0.3}
  model_epochs: 400
  reg_weight: 0.045

# Not in the paper's tables (its reactor experiment is open-loop: `regmpc reactor`): closed-loop MPC
# on Scenario II with a 3 h horizon and the motor-control defaults.
regmpc/TwoPhaseReactor-v0:
  n_timesteps: !!float 3e3
  policy: MlpPolicy
  planner: cem
  horizon: 30
  model_epochs: 50
  reg_weight: 0.1
  regularizer_kwargs: {noise_std: 0.1}
