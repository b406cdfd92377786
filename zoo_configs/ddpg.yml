# DDPG beside RegularizedMPC on the same tasks (the paper compares with DDPG "as reported in PETS"), with
# v5 / project ids (rl_zoo3 2.9 ships only -v4 MuJoCo entries). Settings are the zoo's MuJoCo DDPG defaults
# (learning after 10 000 random steps, N(0, 0.1) action noise; SB3's own learning rate 1e-3, batch 256 and
# [400, 300] networks, which the zoo's entries repeat); budgets match zoo_configs/regmpc.yml.
default: &ddpg_defaults
  n_timesteps: !!float 1e5
  policy: MlpPolicy
  learning_starts: 1000
  noise_type: normal
  noise_std: 0.1

HalfCheetah-v5:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  learning_starts: 10000
  noise_type: normal
  noise_std: 0.1

regmpc/AntGear30-v5:
  n_timesteps: !!float 3e5
  policy: MlpPolicy
  learning_starts: 10000
  noise_type: normal
  noise_std: 0.1

regmpc/CartpoleSwingup-v0:
  <<: *ddpg_defaults
  n_timesteps: !!float 1e4

regmpc/Reacher7DoF-v0:
  <<: *ddpg_defaults
  n_timesteps: !!float 1.5e4

regmpc/Pusher7DoF-v1: &pusher7dof
  <<: *ddpg_defaults
  n_timesteps: !!float 1.5e4

regmpc/Pusher7DoF-v0: *pusher7dof  # PETS's XML, whose object cannot be pushed (the committed v0 results)

regmpc/TwoPhaseReactor-v0:
  <<: *ddpg_defaults
  n_timesteps: !!float 3e4
