# GP-E on Cartpole swing-up (issue 49 item 2): PETS's Gaussian-process baseline (dynamics: gp, the
# expectation of the next state) planned with CEM at the shipped Cartpole settings (400/40 x 5, horizon
# 25), no regulariser, against the agents of pets_tasks.yml. model_epochs counts the Adam steps on the
# GP's marginal likelihood (100 here, at learning rate 0.1, to bound the fit time; not tuned), and
# max_points bounds each fit to 300 transitions. Cost, measured 2026-12-21 on the 2-core AMD EPYC at one
# thread beside another run: 27 minutes a run (planning 1488 s, about 0.15 s an environment step; 50 fits
# 98 s in float32, about 1.5x that since fits are float64).
#
#   regmpc bench run benchmarks/grids/cartpole_gp.yml --out benchmarks/results/cartpole_gp
seeds: [0, 1, 2]
eval_episodes: 3
tasks:
  regmpc/CartpoleSwingup-v0: {timesteps: 10000}
agents:
  gp_e:
    algo: regmpc
    settings: {dynamics: gp, dynamics_kwargs: {max_points: 300}, regularizer: none, model_epochs: 100, learning_rate: 0.1}
