# The whole-run cost of the shipped HalfCheetah-v5 Adam + DAE config, one release against another: the
# same grid run by two trees side by side (one torch thread each), each tree's own code and zoo configs;
# seed 0 timed side by side, seeds 1-2 for the returns.
#
#   regmpc bench run benchmarks/grids/speed_halfcheetah.yml --out benchmarks/results/speed_halfcheetah/<version>
#   (in the other tree: PYTHONPATH=<tree> python -m regmpc bench run ... --out .../<its version>)
seeds: [0, 1, 2]
eval_episodes: 1
tasks:
  HalfCheetah-v5: {timesteps: 10000}
agents:
  adam_dae: {algo: regmpc_adam}
