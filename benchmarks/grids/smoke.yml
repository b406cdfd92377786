# One short run of every kind of agent the runner takes (a few hundred steps of Pendulum-v1): the
# fast test suite runs it, so the runner and the report cannot rot. Not a result.
#
#   regmpc bench run benchmarks/grids/smoke.yml --out bench_smoke && regmpc bench report bench_smoke
seeds: [0]
eval_episodes: 1
tasks:
  Pendulum-v1:
    timesteps: 150
    env_kwargs: {max_episode_steps: 50}
agents:
  cem_dae:
    algo: regmpc
    settings: &tiny
      horizon: 5
      model_epochs: 2
      batch_size: 32
      learning_starts: 50
      planner_kwargs: {population_size: 32, n_elites: 4, iterations: 2}
      dynamics_kwargs: {hidden_sizes: [16]}
      regularizer_kwargs: {hidden_sizes: [16]}
  adam:
    algo: regmpc_adam
    settings: {<<: *tiny, regularizer: none, planner_kwargs: {iterations: 2, n_restarts: 2}}
  pets:
    algo: pets
    settings: {<<: *tiny, n_particles: 2, dynamics_kwargs: {hidden_sizes: [16], ensemble_size: 2}}
  sac:
    algo: sac
    settings: &small_model_free {learning_starts: 50, batch_size: 32, policy_kwargs: {net_arch: [16, 16]}}
  td3:
    algo: td3
    settings: *small_model_free
  ddpg:
    algo: ddpg
    settings: *small_model_free
