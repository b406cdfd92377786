# Cartpole swing-up with Adam + DAE (issue 47 item 4): the paper's Table 3 row (10 iterations at lr 0.001)
# barely moves a plan here. Adam's step on a coordinate is about its learning rate whatever the gradient's
# scale, so 10 iterations move an action at most about 0.01 (0.25 over the 25 steps it spends in the
# warm-started horizon) on actions scaled to [-1, 1]: the plan is the best of 5 random restarts. The same
# row at HalfCheetah's lr 0.1 (10 iterations span the whole action range) and at 0.01, everything else the
# shipped config (pets_tasks.yml's adam_dae, which is lr 0.001).
#
#   regmpc bench run benchmarks/grids/cartpole_adam.yml --out benchmarks/results/cartpole_adam
seeds: [0, 1, 2]
eval_episodes: 3
tasks:
  regmpc/CartpoleSwingup-v0: {timesteps: 10000}
agents:
  adam_dae_lr0.1: {algo: regmpc_adam, settings: {planner_kwargs: {iterations: 10, learning_rate: 0.1}}}
  adam_dae_lr0.01: {algo: regmpc_adam, settings: {planner_kwargs: {iterations: 10, learning_rate: 0.01}}}
