# gear-30 Ant with the paper's objective (issue 47 item 1): the environment pays Ant-v5's reward, and the
# planners plan on the forward velocity less the control cost, without Ant-v5's +1 a step for staying up
# (reward_fn: regmpc/AntGear30Forward-v5). Episodes.csv holds the torso's mean forward velocity (m/s).
# The shipped zoo settings otherwise, as in antgear30.yml, whose runs plan on Ant-v5's own reward.
#
#   regmpc bench run benchmarks/grids/antgear30_forward.yml --out benchmarks/results/antgear30_forward
seeds: [0, 1, 2]
eval_episodes: 1
tasks:
  regmpc/AntGear30-v5: {timesteps: 10000}
agents:
  cem_dae_forward: {algo: regmpc, settings: {reward_fn: regmpc/AntGear30Forward-v5}}
  adam_dae_forward: {algo: regmpc_adam, settings: {reward_fn: regmpc/AntGear30Forward-v5}}
  cem_forward: {algo: regmpc, settings: {reward_fn: regmpc/AntGear30Forward-v5, regularizer: none}}
