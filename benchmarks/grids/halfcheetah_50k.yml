# Longer and costlier HalfCheetah-v5 runs beside halfcheetah.yml (report them together:
# regmpc bench report benchmarks/results/halfcheetah benchmarks/results/halfcheetah_50k -o DIR):
# SAC and TD3 at 50 000 steps (50 episodes) with the zoo's MuJoCo settings (learning after 10 000
# random steps), and PETS (5 members x 20 particles, TS-inf, 4 x 200, CEM 500/50 x 5, horizon 30),
# one seed of 3 episodes: PETS plans over a second per step here (benchmarks/LOG.md), so those 3
# episodes and its evaluation episode take more than an hour; its first episodes are what the
# paper's "faster than PETS in the first episodes" compares.
#
#   regmpc bench run benchmarks/grids/halfcheetah_50k.yml --out benchmarks/results/halfcheetah_50k --cpus-per-run 2
seeds: [0, 1, 2]
eval_episodes: 1
tasks:
  HalfCheetah-v5: {timesteps: 50000}
agents:
  pets: {algo: pets, timesteps: 3000, seeds: [0]}
  sac: {algo: sac, eval_episodes: 5}
  td3: {algo: td3, eval_episodes: 5}
