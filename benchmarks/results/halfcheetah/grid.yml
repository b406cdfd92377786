agents:
  sac:
    algo: sac
    settings:
      learning_starts: 1000
  td3:
    algo: td3
    settings:
      learning_starts: 1000
eval_episodes: 1
seeds:
- 0
tasks:
  HalfCheetah-v5:
    timesteps: 10000
