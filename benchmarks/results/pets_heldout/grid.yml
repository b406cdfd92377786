# The shipped configs on the PETS tasks (pets_tasks.yml, cartpole_adam.yml) on seeds no setting was
# chosen on (issue 47 item 5): every setting was chosen on seeds 0-2; seeds 3-5 are held out and only
# ever reported, never tuned on. Budgets and evaluation as in pets_tasks.yml; cem_dae is `regmpc`,
# adam_dae is `regmpc_adam` (Cartpole at lr 0.1 since 0.6.0, the runs of cartpole_adam.yml's adam_dae_lr0.1).
# Minutes a run on an AVX2-only CPU, two runs side by side: pets_tasks.yml's header.
#
#   regmpc bench run benchmarks/grids/pets_heldout.yml --out benchmarks/results/pets_heldout \
#       --tasks regmpc/Reacher7DoF-v0 --agents adam_dae
seeds: [3, 4, 5]
eval_episodes: 3
tasks:
  regmpc/CartpoleSwingup-v0: {timesteps: 10000}
  regmpc/Reacher7DoF-v0: {timesteps: 6000}
  regmpc/Pusher7DoF-v1: {timesteps: 6000}
agents:
  cem_dae: {algo: regmpc}
  adam_dae: {algo: regmpc_adam}
