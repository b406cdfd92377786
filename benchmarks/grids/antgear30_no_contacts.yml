# Issue 16: AntGear30 without the 78 contact-force observations (Ant-v5's
# include_cfrc_ext_in_observation=False: 27 dimensions, qpos[2:] and qvel). antgear30.yml's Adam + DAE
# seed 0 never left the random policy's level, and its model's fitting NLL climbed from -5.0 to
# +147 over the episodes while its one-step error on the joint and root velocities stayed at
# 0.3-0.9 of their variance; fitted on the same random episodes with and without the contact
# forces, the 27-dimensional model's one-step error is about half (benchmarks/probes/ant_contact_forces.py).
# The planner's reward function reads the contact cost from observations 27 on, so here it plans
# without that cost (at most 78 * 5e-4 = 0.04 per step); the environment still pays it.
#
#   regmpc bench run benchmarks/grids/antgear30_no_contacts.yml --out benchmarks/results/antgear30_no_contacts
seeds: [0, 1, 2]
eval_episodes: 1
tasks:
  regmpc/AntGear30-v5: {timesteps: 10000, env_kwargs: {include_cfrc_ext_in_observation: false}}
agents:
  adam_dae: {algo: regmpc_adam}
  adam: {algo: regmpc_adam, settings: {regularizer: none}}
  # PETS's ensemble (5 members, TS-inf), as on HalfCheetah where it brought the executed plans'
  # imagined and real returns together; 300 model epochs instead of 1000 so a run fits in about an
  # hour on one core (the ensemble's fit is about 3x the single network's), the DAE keeps its 1000.
  adam_dae_ens5_epochs300:
    algo: regmpc_adam
    settings: {dynamics_kwargs: {ensemble_size: 5}, n_particles: 5, propagation: ts_inf, model_epochs: 300, regularizer_epochs: 1000}
    seeds: [0]
  # Its return rose to 946 in episode 5 and fell to -152 while the imagined return fell too: the 4
  # random restarts start uniform in [-1, 1] (control cost about 1.3 a step, above the healthy reward's
  # 1), so only the warm start can win and a drifted one never comes back within 10 steps of lr 0.075.
  # The same with the random restarts drawn within 0.2 of the bounds' half-width around zero.
  adam_dae_ens5_epochs300_restarts0.2:
    algo: regmpc_adam
    settings:
      dynamics_kwargs: {ensemble_size: 5}
      n_particles: 5
      propagation: ts_inf
      model_epochs: 300
      regularizer_epochs: 1000
      planner_kwargs: {iterations: 10, learning_rate: 0.075, restart_scale: 0.2}
    seeds: [0, 1, 2]  # seeds 1-2 from 2026-12-17 on, resumable across sessions (bench run keeps checkpoints)
  # Planned from the states of episode 3 on the fitted model, no planner finds a walking plan (Adam at
  # other rates and iterations, CEM 500/50 x 5, with and without the DAE, a lighter control cost:
  # benchmarks/probes/ant_planner_probe.py): the model knows standing, not walking. The paper's appendix
  # reports that random noise on the planned actions helps exploration; the same with N(0, 0.3^2)
  # on every executed action while learning (the evaluation episode plans without it).
  adam_dae_ens5_epochs300_restarts0.2_noise0.3:
    algo: regmpc_adam
    settings:
      dynamics_kwargs: {ensemble_size: 5}
      n_particles: 5
      propagation: ts_inf
      model_epochs: 300
      regularizer_epochs: 1000
      planner_kwargs: {iterations: 10, learning_rate: 0.075, restart_scale: 0.2}
      noise_type: normal
      noise_std: 0.3
    seeds: [0]
  # Noise around a standing plan gave data around standing. Optimism instead (issue 47 item 2): every
  # training plan's objective gains exploration_bonus times its particles' spread (the variance across the 5
  # members' particles of each predicted state, in units of the data's spread, averaged over the entries and
  # summed over the horizon), which grows where the members disagree: plans into what the model does not know,
  # where the DAE alone keeps them in the standing data. A first try at exploration_bonus 1.0 (stopped after 3
  # episodes, 2026-12-21; benchmarks/LOG.md) found the executed plans' spread at 4124 and 1279 in episodes 2-3,
  # a hundred times the 35 or so a standing plan earns over the horizon: the bonus alone chose the plans, which
  # flailed in place (|a| 0.8, x velocity -0.01 m/s, returns -2079 and -1745). 0.01 puts such a spread at
  # 10-40, beside the reward and the DAE penalty (13-113 at alpha 0.03) rather than above them.
  # Its seed 0 stood through episodes 2-4 (856, 933, 944; spread 9-20): paused, resumable, not worth resuming as is.
  adam_dae_ens5_epochs300_restarts0.2_bonus0.01:
    algo: regmpc_adam
    settings:
      dynamics_kwargs: {ensemble_size: 5}
      n_particles: 5
      propagation: ts_inf
      model_epochs: 300
      regularizer_epochs: 1000
      planner_kwargs: {iterations: 10, learning_rate: 0.075, restart_scale: 0.2}
      exploration_bonus: 0.01
    seeds: [0]
