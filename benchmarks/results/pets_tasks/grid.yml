# The PETS tasks of the paper's Fig. 5: Cartpole swing-up (the paper's 50 episodes of 200 steps),
# Reacher and Pusher (the first 40 of the paper's 100 episodes of 150 steps), CEM + DAE and Adam + DAE
# at the shipped zoo settings and the same planners without the regulariser. Both networks are refitted
# on all the data after every episode, so episodes grow slower: a 100-episode Reacher run is about
# 4 hours on one core, longer than a working session here, whose checkpoints (gitignored) do not
# outlive it; 40 episodes take about 40 minutes on an AMX CPU (bfloat16 planning). On an AVX2-only one
# (float32), two runs side by side, Adam took 23-40 minutes, Adam + DAE 41-47 on Reacher and 69-80 on Pusher,
# CEM 36-54 and CEM + DAE 72-103 on Reacher, CEM 34-38 and CEM + DAE 78-88 on Pusher,
# CEM 55-70 and CEM + DAE 148 on Cartpole.
# About 12 hours on 2 AMX cores in all, seed by seed. Pusher7DoF-v0 is PETS's XML, whose object the arm
# cannot push on MuJoCo 3 and later (benchmarks/LOG.md, "No Pusher agent pushes the object"); its runs
# stay for the record, and Pusher7DoF-v1 (the object Gymnasium's Pusher-v5 has) is the task to run.
# The committed Cartpole Adam runs planned at Table 3's lr 0.001, the shipped config until 0.6.0; since then
# it has 0.1 (its runs: cartpole_adam.yml, agent adam_dae_lr0.1), so a new run of these agents plans at 0.1.
#
# SAC, TD3 and DDPG (the zoo's settings, zoo_configs/) run at the same steps on the tasks whose object can
# be pushed, for the paper's "competitive with DDPG" claim; a few minutes a run on one core.
#
#   regmpc bench run benchmarks/grids/pets_tasks.yml --out benchmarks/results/pets_tasks --cpus-per-run 2
seeds: [0, 1, 2]
eval_episodes: 3
tasks:
  regmpc/CartpoleSwingup-v0: {timesteps: 10000}
  regmpc/Reacher7DoF-v0: {timesteps: 6000}
  regmpc/Pusher7DoF-v0: {timesteps: 6000}
  regmpc/Pusher7DoF-v1: {timesteps: 6000}
agents:
  cem_dae: {algo: regmpc}
  cem: {algo: regmpc, settings: {regularizer: none}}
  adam_dae: {algo: regmpc_adam}
  adam: {algo: regmpc_adam, settings: {regularizer: none}}
  sac: {algo: sac, tasks: &model_free_tasks [regmpc/CartpoleSwingup-v0, regmpc/Reacher7DoF-v0, regmpc/Pusher7DoF-v1]}
  td3: {algo: td3, tasks: *model_free_tasks}
  ddpg: {algo: ddpg, tasks: *model_free_tasks}
