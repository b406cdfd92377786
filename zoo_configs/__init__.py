"""rl-zoo-style YAML per zoo algorithm, shipped inside the package as ``regmpc.zoo_configs``."""
