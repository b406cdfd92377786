# The shipped HalfCheetah-v5 configs on seeds no setting was chosen on: every setting of the
# shipped configs was chosen on seeds 0-2 (halfcheetah.yml); seeds 3-5 are held out and only ever
# reported, never tuned on. Budget and evaluation as in halfcheetah.yml.
#
#   regmpc bench run benchmarks/grids/halfcheetah_heldout.yml --out benchmarks/results/halfcheetah_heldout --agents adam_dae
seeds: [3, 4, 5]
eval_episodes: 1
tasks:
  HalfCheetah-v5: {timesteps: 10000}
agents:
  adam_dae: {algo: regmpc_adam}
  cem_dae: {algo: regmpc}
