# Issue 16: why CEM + DAE learns HalfCheetah-v5 so much more slowly than Adam + DAE. The shipped CEM
# settings (zoo_configs/regmpc.yml, the paper's Table 3: 100 epochs, alpha 2.0, DAE noise 0.1) differ
# from Adam's (200 epochs, alpha 1.0, DAE noise 0.2) in the model and the regulariser as well as the
# planner. Its diagnostics (halfcheetah.yml's cem_dae, seed 0) show the executed plans imagining a
# 30-step return of 43-58 from episode 4 on where reality gives -2 to 5 (Adam + DAE: 68-94 against
# 26-61), with a model whose validation error is about twice Adam + DAE's. Seed 0, one change at a
# time from the shipped CEM + DAE; the baseline is halfcheetah.yml's cem_dae seed 0. Report together:
#   regmpc bench report benchmarks/results/halfcheetah benchmarks/results/halfcheetah_cem_ablation -o DIR
#
#   regmpc bench run benchmarks/grids/halfcheetah_cem_ablation.yml --out benchmarks/results/halfcheetah_cem_ablation
seeds: [0]
eval_episodes: 1
tasks:
  HalfCheetah-v5: {timesteps: 10000}
# Every agent but cem_dae_adam_model changes one thing of the config CEM + DAE shipped until 0.6.1 (the paper's
# Table 3 row), written out here (shipped_config: false) since the shipped config became cem_dae_adam_model's.
agents:
  # Everything but the planner as Adam + DAE has it: if this learns like Adam + DAE, the settings
  # are the cause; if not, the planner is.
  cem_dae_adam_settings:
    algo: regmpc
    shipped_config: false
    settings: &table3
      planner: cem
      horizon: 30
      planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5}
      regularizer_kwargs: {noise_std: 0.2}
      model_epochs: 200
      reg_weight: 1.0
  # The model alone: twice the fitting.
  cem_dae_epochs200:
    algo: regmpc
    shipped_config: false
    settings: {<<: *table3, regularizer_kwargs: {noise_std: 0.1}, model_epochs: 200, reg_weight: 2.0}
  # The search's reach: CEM samples with std 0.5 around the warm start (a quarter of the bounds'
  # width), and selecting 50 of 500 candidates by a model's score picks the ones the model
  # overrates most (imagined 43-58, real -2 to 5); half the spread keeps it nearer the data, as
  # Adam's small steps from the warm start do.
  cem_dae_std0.25:
    algo: regmpc
    shipped_config: false
    settings:
      <<: *table3
      planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5, initial_std: 0.25}
      regularizer_kwargs: {noise_std: 0.1}
      model_epochs: 100
      reg_weight: 2.0
  # How CEM turns its scores into a plan (issue 47 item 3): the mean of the final elites is a plan
  # nobody scored, which on a multi-modal objective can fall between two gaits; the best sampled
  # candidate is one the regularised objective scored highest.
  cem_dae_best:
    algo: regmpc
    shipped_config: false
    settings:
      <<: *table3
      planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5, execute: best}
      regularizer_kwargs: {noise_std: 0.1}
      model_epochs: 100
      reg_weight: 2.0
  # The same 2500 model rollouts per step spent on more, smaller iterations: the distribution moves
  # further from the warm start in small steps.
  cem_dae_pop100_iter25:
    algo: regmpc
    shipped_config: false
    settings:
      <<: *table3
      planner_kwargs: {population_size: 100, n_elites: 10, iterations: 25}
      regularizer_kwargs: {noise_std: 0.1}
      model_epochs: 100
      reg_weight: 2.0
  # CEM on everything Adam + DAE's shipped config plans with (zoo_configs/regmpc_adam.yml): the ensemble of 5
  # with 5 particles (TS-inf), horizon 15, the shaped planning reward, 200 epochs, alpha 1, DAE noise 0.2;
  # the population cut to 200 so a step costs what the shipped CEM's does: 200 candidates x 5 particles x 15
  # steps x 5 iterations = 500 x 1 x 30 x 5 = 75 000 model rows an environment step. If this learns, the
  # settings held CEM back; if not, the planner does.
  cem_dae_adam_model:
    algo: regmpc
    settings: &adam_model
      horizon: 15
      planner_kwargs: {population_size: 200, n_elites: 20, iterations: 5}
      dynamics_kwargs: {ensemble_size: 5}
      n_particles: 5
      propagation: ts_inf
      reward_fn: HalfCheetah-v5/upright-shaped
      model_epochs: 200
      reg_weight: 1.0
      regularizer_kwargs: {noise_std: 0.2}
    # Episodes 8-10 at seeds 0-2: 1442, 2571, 1484 (the Table 3 row: 250); shipped since 0.7.0.
    seeds: [0, 1, 2]
  # The same without the regulariser: "CEM + DAE beats CEM" at the shipped CEM settings (issue 47). Episodes 8-10
  # at seeds 0-2: 2554, 3013, 3134: at alpha 1 the DAE holds CEM back.
  cem_adam_model:
    algo: regmpc
    settings: {<<: *adam_model, regularizer: none}
    seeds: [0, 1, 2]
  # The penalty's weight for CEM: alpha 1 was chosen for Adam, whose few local candidates stay near the warm start;
  # CEM selects 20 of 200 far-spread candidates by the regularised score, and at seed 0 it learned faster without
  # the DAE (cem_adam_model 2554 against 1442). A quarter of the weight asks whether a lighter penalty keeps the
  # DAE's benefit without holding CEM back. Chosen on seeds 0-2 only. Seed 0: 3005 (seeds 1-2 not run yet).
  cem_dae_alpha0.25:
    algo: regmpc
    shipped_config: false
    settings: {<<: *adam_model, reg_weight: 0.25}
    seeds: [0, 1, 2]
