# The MB-MPO setting of the paper's Fig. 6 (issue 49 item 4): HalfCheetah-v5 with 200-step episodes
# (env_kwargs max_episode_steps; the registered HalfCheetah-v5 reward applies unchanged), 5 000 random steps
# first as MB-MPO's code did, the paper's Table 4 settings (CEM: 5 iterations, 20 epochs, alpha 2, DAE noise
# 0.2; Adam: 10 iterations, 40 epochs, lr 0.1, alpha 1, DAE noise 0.1; horizon 30, Table 5; one network and the
# plain reward, as the paper ran it, not the shipped Adam config's ensemble and shaped planning reward), beside
# SAC, TD3, DDPG and PETS at the same steps. 100 episodes (20 000 steps): MB-MPO's curves are published only as figures,
# which this machine cannot read, so the span is what two cores can run (measured at one torch thread beside
# another run: CEM + DAE 70 minutes a seed, Adam + DAE 36; PETS would take about 12 hours a seed, not run).
# Fig. 6 plots the mean return of the last 20 episodes (`regmpc bench report --curve-window 20`); episodes.csv
# has every episode's. Results: BENCHMARKS.md, "HalfCheetah-v5, 200-step episodes".
#
#   regmpc bench run benchmarks/grids/halfcheetah_200.yml --out benchmarks/results/halfcheetah_200
seeds: [0, 1, 2]
eval_episodes: 3
tasks:
  HalfCheetah-v5: {timesteps: 20000, env_kwargs: {max_episode_steps: 200}}
agents:
  cem_dae:
    algo: regmpc
    shipped_config: false  # Table 4's settings alone, not the shipped HalfCheetah-v5 config's ensemble and shaped reward
    settings:
      learning_starts: 5000
      horizon: 30
      planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5}
      model_epochs: 20
      reg_weight: 2.0
      regularizer_kwargs: {noise_std: 0.2}
  adam_dae:
    algo: regmpc_adam
    settings:
      learning_starts: 5000
      horizon: 30
      planner_kwargs: {iterations: 10, learning_rate: 0.1}
      model_epochs: 40
      reg_weight: 1.0
      regularizer_kwargs: {noise_std: 0.1}
      dynamics_kwargs: {ensemble_size: 1}
      n_particles: 1
      propagation: expectation
      reward_fn: HalfCheetah-v5
  pets: {algo: pets, settings: {learning_starts: 5000}, seeds: [0]}
  sac: {algo: sac, settings: {learning_starts: 5000}}
  td3: {algo: td3, settings: {learning_starts: 5000}}
  ddpg: {algo: ddpg, settings: {learning_starts: 5000}}
