# Issue 47 item 3: does CEM + DAE's learning in the MB-MPO setting (halfcheetah_200.yml: 200-step episodes, the
# paper's Table 4 settings, about 3.5 a step by 10 000 steps, against 1.8 for the shipped CEM + DAE in 1000-step
# episodes) carry over to the 1000-step task? What differs there besides the episode length: a fit every 200
# steps (train_freq), 5 000 random steps first, one network, 500/50 x 5 over 30 steps, 20 epochs, alpha 2, DAE
# noise 0.2, the plain reward. Seeds 0-2 (settings are chosen on them); beside halfcheetah.yml's runs at equal steps.
#
#   regmpc bench run benchmarks/grids/halfcheetah_fit_often.yml --out benchmarks/results/halfcheetah_fit_often
seeds: [0, 1, 2]
eval_episodes: 1
tasks:
  HalfCheetah-v5: {timesteps: 10000}
agents:
  # halfcheetah_200.yml's cem_dae as it is, on 1000-step episodes: a fit every 200 steps, as there.
  cem_dae_table4_fit200:
    algo: regmpc
    shipped_config: false
    settings: &table4
      learning_starts: 5000
      horizon: 30
      planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5}
      model_epochs: 20
      reg_weight: 2.0
      regularizer_kwargs: {noise_std: 0.2}
      train_freq: 200
  # The same with a fit after every episode (the paper's Algorithm 1): what the frequent fits are worth.
  cem_dae_table4:
    algo: regmpc
    shipped_config: false
    settings: {<<: *table4, train_freq: [1, episode]}
  # The shipped CEM + DAE (zoo_configs/regmpc.yml: Adam's ensemble, horizon 15 and shaped reward; 1832 [1442, 2571]
  # over episodes 8-10 at seeds 0-2, halfcheetah_cem_ablation.yml's cem_dae_adam_model) with a fit every 200 steps:
  # five fits an episode, so about five times its 6 minutes of fitting a run.
  cem_dae_fit200:
    algo: regmpc
    settings: {train_freq: 200}
