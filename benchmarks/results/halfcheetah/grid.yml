agents:
  cem_dae_float32:
    algo: regmpc
    seeds:
    - 0
    settings:
      planning_dtype: float32
eval_episodes: 1
seeds:
- 0
tasks:
  HalfCheetah-v5:
    timesteps: 10000
