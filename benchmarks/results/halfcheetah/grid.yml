# The paper's Half-cheetah comparison (Table 1 / Fig. 5) at equal steps: 10 episodes of 1000 steps.
# RegularizedMPC's settings are the shipped zoo configs' HalfCheetah-v5 entries (the paper's Table 3:
# CEM 500/50 x 5, 100 epochs, alpha 2.0, DAE noise 0.1; Adam 10 iterations at lr 0.1, 200 epochs,
# alpha 1.0, DAE noise 0.2; horizon 30; since 0.4.2 Adam plans on PETS's ensemble of 5, TS-infinity, and
# since 0.4.3 15 steps ahead);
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
  cem_dae_float32: {algo: regmpc, seeds: [0], settings: {planning_dtype: float32}}
  cem: {algo: regmpc, settings: {regularizer: none}}
  sac: {algo: sac, settings: {learning_starts: 1000}}
  td3: {algo: td3, settings: {learning_starts: 1000}}
  ddpg: {algo: ddpg, settings: {learning_starts: 1000}}
