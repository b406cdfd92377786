# gear-30 Ant planned the way HalfCheetah-v5's CEM learned (issue 47 items 1-3). On HalfCheetah the shipped
# CEM + DAE went from 250 to 1832 over episodes 8-10 when it planned on Adam's model settings: PETS's ensemble
# of 5 with 5 TS-infinity particles, 15 steps ahead instead of 30, 200 x 20 candidates. The Ant configs have
# never planned that way: the shipped CEM + DAE is the paper's single network 35 steps ahead, whose 30-step
# forecast errs by 0.9-2.8 of the data's variance (benchmarks/LOG.md). Here the same recipe on Ant, planning
# on the paper's objective (forward velocity less the control cost) while Ant-v5's reward is paid, without the
# contact forces in the observation (half the one-step error; the forward objective does not read them).
# The DAE keeps Ant's noise (0.3) and alpha (0.045). episodes.csv has the torso's mean forward velocity.
#
#   regmpc bench run benchmarks/grids/antgear30_cheetah_recipe.yml --out benchmarks/results/antgear30_cheetah_recipe
seeds: [0, 1, 2]
eval_episodes: 1
tasks:
  regmpc/AntGear30-v5: {timesteps: 10000, env_kwargs: {include_cfrc_ext_in_observation: false}}
agents:
  cem_dae_ens5_h15_forward:
    algo: regmpc
    settings: &recipe
      horizon: 15
      planner_kwargs: {population_size: 200, n_elites: 20, iterations: 5}
      model_epochs: 200
      dynamics_kwargs: {ensemble_size: 5}
      n_particles: 5
      propagation: ts_inf
      reward_fn: regmpc/AntGear30Forward-v5
  cem_ens5_h15_forward:
    algo: regmpc
    settings: {<<: *recipe, regularizer: none}
    seeds: [0]
  # Optimism in reward units: training plans are scored by the particles' mean return plus one standard
  # deviation of their returns across the ensemble's members (exploration_measure: return_std), so a plan the
  # members disagree would move the ant forward is tried; the control cost still charges flailing.
  cem_dae_ens5_h15_forward_ucb1:
    algo: regmpc
    settings: {<<: *recipe, exploration_bonus: 1.0, exploration_measure: return_std}
    seeds: [0]
