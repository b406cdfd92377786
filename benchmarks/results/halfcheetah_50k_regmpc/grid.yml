# RegularizedMPC past ten episodes (issue 48): the shipped HalfCheetah-v5 Adam + DAE config and the same
# planner without the DAE for 50 episodes of 1000 steps, each fit bounded to 2 000 000 samples
# (fit_samples): up to 10 000 transitions that is the shipped 200 passes, so the first ten episodes are
# the shipped config's; after that the passes fall as the data grows (50 000 transitions: 40), so an
# episode costs about what episode 10 does. episodes.csv has each episode's planning_s and fit_s.
# adam_dae_fade10_20 is the shipped config whose penalty weight falls to 0 between fits 10 and 20
# (reg_weight_fade): the DAE for the first ten planned episodes, none from episode 21.
# SAC and TD3 at 50 000 steps are in halfcheetah_50k.yml. About 5 hours a run on one core.
#
#   regmpc bench run benchmarks/grids/halfcheetah_50k_regmpc.yml --out benchmarks/results/halfcheetah_50k_regmpc
seeds: [0, 1, 2]
eval_episodes: 1
tasks:
  HalfCheetah-v5: {timesteps: 50000}
agents:
  adam_dae: {algo: regmpc_adam, settings: {fit_samples: 2000000}}
  adam: {algo: regmpc_adam, settings: {fit_samples: 2000000, regularizer: none}, seeds: [0]}
  adam_dae_fade10_20: {algo: regmpc_adam, settings: {fit_samples: 2000000, reg_weight_fade: [10, 20]}, seeds: [0]}
