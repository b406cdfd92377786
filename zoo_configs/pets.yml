# PETS (rl_zoo3 algorithm "pets"): Chua et al. 2018's settings (handful-of-trials dmbrl/config):
# ensemble of 5 bootstrapped probabilistic networks, 20 particles, TS-infinity, CEM with its
# per-task population / elites / iterations / momentum 0.1, 5 epochs per episode.
#
#   regmpc zoo train --algo pets --env regmpc/CartpoleSwingup-v0 -conf zoo_configs/pets.yml

# For an id without an entry of its own: small enough that 10 000 steps of a small task (Pendulum-v1)
# take minutes on 2 cores, not hours (benchmarks/LOG.md, "The default entry"); the paper's settings are the entries below.
default:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  planner_kwargs: {population_size: 100, n_elites: 10, iterations: 3}
  horizon: 15
  n_particles: 5

regmpc/CartpoleSwingup-v0:
  n_timesteps: !!float 1e4
  policy: MlpPolicy
  horizon: 25
  planner_kwargs: {population_size: 400, n_elites: 40, iterations: 5}
  dynamics_kwargs: {hidden_sizes: [500, 500, 500]}

regmpc/Reacher7DoF-v0:
  n_timesteps: !!float 1.5e4
  policy: MlpPolicy
  horizon: 25
  planner_kwargs: {population_size: 400, n_elites: 40, iterations: 5}
  dynamics_kwargs: {hidden_sizes: [200, 200, 200, 200]}

regmpc/Pusher7DoF-v1: &pusher7dof
  n_timesteps: !!float 1.5e4
  policy: MlpPolicy
  horizon: 25
  planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5}
  dynamics_kwargs: {hidden_sizes: [200, 200, 200]}

regmpc/Pusher7DoF-v0: *pusher7dof  # PETS's XML, whose object cannot be pushed (the committed v0 results)

HalfCheetah-v5:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  horizon: 30
  planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5}
  dynamics_kwargs: {hidden_sizes: [200, 200, 200, 200]}

regmpc/AntGear30-v5:     # not a PETS task; HalfCheetah's settings with the paper's Ant horizon
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  horizon: 35
  planner_kwargs: {population_size: 500, n_elites: 50, iterations: 5}
  dynamics_kwargs: {hidden_sizes: [200, 200, 200, 200]}

regmpc/TwoPhaseReactor-v0:
  n_timesteps: !!float 3e3
  policy: MlpPolicy
  horizon: 30
