# The paper's Ant (gear 30), 10 episodes of 1000 steps: RegularizedMPC with CEM + DAE and Adam + DAE
# at the shipped zoo settings (the paper's Table 3 / 5), the same planners without the regulariser,
# and SAC, TD3 and DDPG at the same 10 000 steps (learning after 1000 random steps).
#
#   regmpc bench run benchmarks/grids/antgear30.yml --out benchmarks/results/antgear30 --cpus-per-run 2
seeds: [0, 1, 2]
eval_episodes: 1
tasks:
  regmpc/AntGear30-v5: {timesteps: 10000}
agents:
  cem_dae: {algo: regmpc}
  adam_dae: {algo: regmpc_adam}
  cem: {algo: regmpc, settings: {regularizer: none}}
  adam: {algo: regmpc_adam, settings: {regularizer: none}}
  sac: {algo: sac, settings: {learning_starts: 1000}}
  td3: {algo: td3, settings: {learning_starts: 1000}}
  ddpg: {algo: ddpg, settings: {learning_starts: 1000}}
