# SAC and TD3 on HalfCheetah-v5 at 50 000 steps (50 episodes), the paper's longer model-free budget,
# with the zoo's MuJoCo settings (learning starts after 10 000 random steps).
#
#   regmpc bench run benchmarks/grids/halfcheetah_50k.yml --out benchmarks/results/halfcheetah_50k --cpus-per-run 2
seeds: [0, 1, 2]
eval_episodes: 5
tasks:
  HalfCheetah-v5: {timesteps: 50000}
agents:
  sac: {algo: sac}
  td3: {algo: td3}
