# gear-30 Ant to 50 000 steps (issue 48): the best DAE agent at 10 000 steps (CEM + DAE, shipped
# settings, planning on the paper's forward objective while Ant-v5's reward is paid; episodes.csv has
# the torso's forward velocity) and the same planner without the DAE, each fit bounded to 4 000 000
# samples (the shipped 400 passes up to 10 000 transitions), beside SAC and TD3 at the zoo's settings.
#
#   regmpc bench run benchmarks/grids/antgear30_50k.yml --out benchmarks/results/antgear30_50k
seeds: [0, 1, 2]
eval_episodes: 1
tasks:
  regmpc/AntGear30-v5: {timesteps: 50000}
agents:
  cem_dae_forward: {algo: regmpc, settings: {fit_samples: 4000000, reward_fn: regmpc/AntGear30Forward-v5}}
  cem_forward: {algo: regmpc, settings: {fit_samples: 4000000, reward_fn: regmpc/AntGear30Forward-v5, regularizer: none}, seeds: [0]}
  sac: {algo: sac, eval_episodes: 5}
  td3: {algo: td3, eval_episodes: 5}
