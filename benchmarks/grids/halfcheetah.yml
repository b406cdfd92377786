# The paper's Half-cheetah comparison (Table 1 / Fig. 5) at equal steps: 10 episodes of 1000 steps.
# RegularizedMPC's settings are the shipped zoo configs' HalfCheetah-v5 entries (the paper's Table 3:
# CEM 500/50 x 5, 100 epochs, alpha 2.0, DAE noise 0.1; Adam 10 iterations at lr 0.1, 200 epochs,
# alpha 1.0, DAE noise 0.2; horizon 30; since 0.4.2 Adam plans on PETS's ensemble of 5, TS-infinity, and
# since 0.4.3 15 steps ahead; since 0.7.0 CEM plans on Adam's model, penalty and horizon with 200/20 x 5,
# and this folder's CEM runs, of the Table 3 row, are reported as 'earlier settings': the new CEM + DAE's
# seeds are halfcheetah_cem_ablation.yml's cem_dae_adam_model);
# "without regulariser" is the same with regularizer: none. The Adam runs of the paper's single
# network (0.4.1's config) are kept in benchmarks/results/halfcheetah_paper_adam/.
# SAC, TD3 and DDPG start learning after 1000 random steps (the zoo's 10 000 would leave them nothing to
# learn from in this budget). cem_dae_float32 is one run planning in float32, for the wall-clock
# comparison of planning_dtype (benchmarks/LOG.md). The 50 000-step model-free runs: halfcheetah_50k.yml.
#
#   regmpc bench run benchmarks/grids/halfcheetah.yml --out benchmarks/results/halfcheetah --cpus-per-run 2
seeds: [0, 1, 2]
eval_episodes: 1
tasks:
  HalfCheetah-v5: {timesteps: 10000}
agents:
  cem_dae: {algo: regmpc}
  adam_dae: {algo: regmpc_adam}
  adam: {algo: regmpc_adam, settings: {regularizer: none}}
  cem_dae_float32:  # CEM + DAE as shipped until 0.6.1 (the paper's Table 3 row), planning in float32
    algo: regmpc
    shipped_config: false
    seeds: [0]
    settings:
      planner: cem
      horizon: 30
      planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5}
      regularizer_kwargs: {noise_std: 0.1}
      model_epochs: 100
      reg_weight: 2.0
      planning_dtype: float32
  cem: {algo: regmpc, settings: {regularizer: none}}
  sac: {algo: sac, settings: {learning_starts: 1000}}
  td3: {algo: td3, settings: {learning_starts: 1000}}
  ddpg: {algo: ddpg, settings: {learning_starts: 1000}}
