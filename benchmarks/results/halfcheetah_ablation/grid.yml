# Issue 16's ablations: what each candidate cause is worth for Adam + DAE, one change at a time from
# the paper's HalfCheetah settings (Table 3: horizon 30, 10 Adam iterations at lr 0.1, 200 epochs,
# alpha 1.0, DAE noise 0.2, one network; zoo_configs/regmpc_adam.yml's entry until 0.4.2 shipped
# PETS's ensemble), pinned here with shipped_config: false so a change to the shipped config leaves
# these runs' base alone. First round on the exact-reward cheetah (regmpc/HalfCheetahDisplacement-v5),
# 10 episodes, seed 0; its unchanged baseline is adam_dae of halfcheetah_reward.yml (same task,
# settings and seed). What helps there is tried on HalfCheetah-v5 itself, beside halfcheetah.yml's
# adam_dae. Report them together:
#   regmpc bench report benchmarks/results/halfcheetah benchmarks/results/halfcheetah_reward \
#       benchmarks/results/halfcheetah_ablation -o DIR
#
#   regmpc bench run benchmarks/grids/halfcheetah_ablation.yml --out benchmarks/results/halfcheetah_ablation
seeds: [0]
eval_episodes: 1
tasks:
  regmpc/HalfCheetahDisplacement-v5: {timesteps: 10000}
  HalfCheetah-v5: {timesteps: 10000}
agents:
  # Adam's step: its last iteration stopped improving on its first from episode 7 (diagnostics).
  adam_dae_lr0.03:
    algo: regmpc_adam
    shipped_config: false
    settings:
      <<: &paper {planner: adam, horizon: 30, planner_kwargs: {iterations: 10, learning_rate: 0.1},
                  regularizer_kwargs: {noise_std: 0.2}, model_epochs: 200, reg_weight: 1.0}
      planner_kwargs: {iterations: 10, learning_rate: 0.03}
    tasks: [regmpc/HalfCheetahDisplacement-v5]
  # The model's 30-step error is at the observations' own variance: plan only as far as it predicts.
  adam_dae_h15: {algo: regmpc_adam, shipped_config: false, settings: {<<: *paper, horizon: 15}, seeds: [0, 1, 2]}
  # Exploration: the paper's appendix finds noise on the executed actions helps.
  adam_dae_noise0.1:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, noise_type: normal, noise_std: 0.1}
    tasks: [regmpc/HalfCheetahDisplacement-v5]
  # More optimisation per step.
  adam_dae_iters20:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, planner_kwargs: {iterations: 20, learning_rate: 0.1}}
    tasks: [regmpc/HalfCheetahDisplacement-v5]
  # The penalty weight, the paper's most important setting: Fig. 3 (benchmarks/LOG.md) shows Adam still
  # exploiting the 5-episode model at alpha 1 (imagined 86 against real 11), so three times the
  # shipped one, and a third of it.
  adam_dae_alpha3: {algo: regmpc_adam, shipped_config: false, settings: {<<: *paper, reg_weight: 3.0}, tasks: [regmpc/HalfCheetahDisplacement-v5]}
  adam_dae_alpha0.3: {algo: regmpc_adam, shipped_config: false, settings: {<<: *paper, reg_weight: 0.3}, tasks: [regmpc/HalfCheetahDisplacement-v5]}
  # Second round (2026-12-16), on HalfCheetah-v5 itself, seed 0, MuJoCo 4.1.0: the candidates the
  # first round left unmeasured. The first row reruns the paper's settings under 4.1.0 (halfcheetah.yml's
  # adam_dae seed 0 ran on 4.0.1, whose trajectory this one does not replay).
  adam_dae_rerun: {algo: regmpc_adam, shipped_config: false, settings: {<<: *paper}, tasks: [HalfCheetah-v5]}
  # Restarts: 4 of the 5 Adam starts are uniform in the bounds; do they ever win, or only cost?
  adam_dae_restarts1:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, planner_kwargs: {iterations: 10, learning_rate: 0.1, n_restarts: 1}}
    tasks: [HalfCheetah-v5]
  # CEM initialisation of Adam, as the paper does for Reacher and Pusher: 2 CEM iterations of 500/50.
  adam_dae_cem_init:
    algo: regmpc_adam
    shipped_config: false
    settings:
      <<: *paper
      planner_kwargs: {iterations: 10, learning_rate: 0.1, cem_init_iterations: 2, cem_kwargs: {population_size: 500, n_elites: 50}}
    tasks: [HalfCheetah-v5]
  # Model fitting: twice the passes over the data after each episode.
  adam_dae_epochs400: {algo: regmpc_adam, shipped_config: false, settings: {<<: *paper, model_epochs: 400}, tasks: [HalfCheetah-v5]}
  # DAE noise, which the paper names beside alpha as the most important setting: half and twice 0.2.
  adam_dae_daenoise0.1: {algo: regmpc_adam, shipped_config: false, settings: {<<: *paper, regularizer_kwargs: {noise_std: 0.1}}, tasks: [HalfCheetah-v5]}
  adam_dae_daenoise0.4: {algo: regmpc_adam, shipped_config: false, settings: {<<: *paper, regularizer_kwargs: {noise_std: 0.4}}, tasks: [HalfCheetah-v5]}
  # Weight decay on the model's weights, as PETS fits its networks (2.5e-5 to 1e-4 per layer): 200
  # passes over the data after every episode, never reset, may overfit the first episodes.
  adam_dae_wd5e-5: {algo: regmpc_adam, shipped_config: false, settings: {<<: *paper, dynamics_kwargs: {weight_decay: 5.0e-5}}, tasks: [HalfCheetah-v5]}
  # One start (no random restarts) lost most of the return (eps 8-10 ~200); do more starts gain?
  adam_dae_restarts20:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, planner_kwargs: {iterations: 10, learning_rate: 0.1, n_restarts: 20}}
    tasks: [HalfCheetah-v5]
  # The model: the executed plans imagine 50-85 over 30 steps where reality gives -20 to 14 in
  # episodes 2-8 (rerun's diagnostics). PETS's ensemble of 5 bootstrapped networks, one particle per
  # member (TS-infinity), scores a plan by its mean over members, so a plan only one member overrates
  # scores less; the DAE penalty still applies.
  adam_dae_ens5:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, dynamics_kwargs: {ensemble_size: 5}, n_particles: 5, propagation: ts_inf}
    tasks: [HalfCheetah-v5]
    seeds: [0, 1, 2]
  # Third round (2026-12-16): is the DAE still what keeps Adam honest once the ensemble scores plans?
  # The same ensemble without the regulariser.
  adam_ens5:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, regularizer: none, dynamics_kwargs: {ensemble_size: 5}, n_particles: 5, propagation: ts_inf}
    tasks: [HalfCheetah-v5]
    seeds: [0, 1, 2]
  # Fourth round (2026-12-17): the two changes that helped, measured only apart so far, together:
  # the ensemble (as shipped since 0.4.2) planning 15 steps ahead, where its forecast still holds.
  adam_dae_ens5_h15:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, horizon: 15, dynamics_kwargs: {ensemble_size: 5}, n_particles: 5, propagation: ts_inf}
    tasks: [HalfCheetah-v5]
    seeds: [0, 1, 2]
  # Its seed 0 flipped the cheetah onto its back in 7 of 9 planned episodes (pitch 3.3-3.5 rad), its
  # seed 2 in none: plan on the reward less 10 a step per radian of pitch beyond pi/2 (the env's reward
  # is still what the run reports; the cost is zero wherever the cheetah is upright).
  adam_dae_ens5_h15_upright:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, horizon: 15, dynamics_kwargs: {ensemble_size: 5}, n_particles: 5, propagation: ts_inf, reward_fn: HalfCheetah-v5/upright}
    tasks: [HalfCheetah-v5]
    seeds: [0, 1, 2]
  # Fifth round (2026-12-17): the same planner at horizon 15 without the regulariser, so the DAE's
  # worth is known at the horizon that might ship (issue 16 asks for the DAE ahead of it).
  adam_ens5_h15:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, regularizer: none, horizon: 15, dynamics_kwargs: {ensemble_size: 5}, n_particles: 5, propagation: ts_inf}
    tasks: [HalfCheetah-v5]
    seeds: [0, 1, 2]
  # Flips: seed 0 at horizon 15 flipped in 7 of 9 episodes, never at horizon 30 that often; does a
  # 20-step look ahead see the fall coming while its forecast still holds?
  adam_dae_ens5_h20:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, horizon: 20, dynamics_kwargs: {ensemble_size: 5}, n_particles: 5, propagation: ts_inf}
    tasks: [HalfCheetah-v5]
    seeds: [0, 1, 2]
  # Sixth round (2026-12-17): seed 0's flips were planned. Its plans in episode 3 ended the horizon
  # reared up (imagined pitch 2-2.8 rad at the last step, imagined 15-30 over 15 steps against about
  # 1 a step real) and the cheetah went over at step 22. The upright cost above charges every step
  # on its back, so once over, plans chase an escape (imagined -73 to -130) rather than run. Shape
  # the reward with a potential instead: 20 per radian of tilt beyond 1 rad that a step adds, which
  # over a plan is a cost on the tilt it ends with and nothing for staying where it is.
  adam_dae_ens5_h15_shaped:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, horizon: 15, dynamics_kwargs: {ensemble_size: 5}, n_particles: 5, propagation: ts_inf, reward_fn: HalfCheetah-v5/upright-shaped}
    tasks: [HalfCheetah-v5]
    seeds: [0, 1, 2]
  # The same shaped reward without the regulariser: is the DAE still what Adam learns with?
  adam_ens5_h15_shaped:
    algo: regmpc_adam
    shipped_config: false
    settings: {<<: *paper, regularizer: none, horizon: 15, dynamics_kwargs: {ensemble_size: 5}, n_particles: 5, propagation: ts_inf, reward_fn: HalfCheetah-v5/upright-shaped}
    tasks: [HalfCheetah-v5]
    seeds: [0, 1, 2]
  # Seventh round (2026-12-21): exploration the regulariser does not forbid (the paper names the lack of
  # it as its method's limit). The shipped config (zoo_configs/regmpc_adam.yml, 0.6.1) with the DAE
  # penalty rising over the first planned episodes: alpha/4, alpha/2, 3 alpha/4, then alpha. Compare with
  # the shipped config's own seed-0 run on 0.6.1 (benchmarks/results/speed_halfcheetah/0.6.1).
  adam_dae_warmup3:
    algo: regmpc_adam
    settings: {reg_weight_warmup: 3}
    tasks: [HalfCheetah-v5]
    seeds: [0, 1, 2]
  # Speed (issue 46): Adam's 10 iterations add 2% to the warm start's objective on average, about the
  # noise between two iterations' scores (benchmarks/LOG.md, "how much Adam's 10 iterations add"): the plan
  # is mostly the warm start carried from step to step. The shipped config with 5 iterations, about half the
  # planning time, is worth shipping only if it still learns (issue 46: >= 4000 over episodes 8-10, seeds 0-2).
  adam_dae_iter5:
    algo: regmpc_adam
    settings: {planner_kwargs: {iterations: 5, learning_rate: 0.1}}
    tasks: [HalfCheetah-v5]
    seeds: [0, 1, 2]
