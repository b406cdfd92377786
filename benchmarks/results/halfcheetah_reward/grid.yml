# Issue 16's first candidate cause: HalfCheetah-v5's reward pays the x displacement of the step,
# which the observation does not hold, so planning scores plans with a velocity stand-in. The same
# agents as halfcheetah.yml on regmpc/HalfCheetahDisplacement-v5, whose observation appends that
# displacement, so the reward function is exact. Report both together:
#   regmpc bench report benchmarks/results/halfcheetah benchmarks/results/halfcheetah_reward -o DIR
#
#   regmpc bench run benchmarks/grids/halfcheetah_reward.yml --out benchmarks/results/halfcheetah_reward --cpus-per-run 2
seeds: [0, 1, 2]
eval_episodes: 1
tasks:
  regmpc/HalfCheetahDisplacement-v5: {timesteps: 10000}
agents:
  adam_dae: {algo: regmpc_adam}
  cem_dae: {algo: regmpc}
