# Issue 16: AntGear30 without the 78 contact-force observations (Ant-v5's
# include_cfrc_ext_in_observation=False: 27 dimensions, qpos[2:] and qvel). antgear30.yml's Adam + DAE
# seed 0 never left the random policy's level, and its model's fitting NLL climbed from -5.0 to
# +147 over the episodes while its one-step error on the joint and root velocities stayed at
# 0.3-0.9 of their variance; fitted on the same random episodes with and without the contact
# forces, the 27-dimensional model's one-step error is about half (benchmarks/ant_contact_forces.py).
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
