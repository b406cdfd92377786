"""What a person runs: the ``regmpc`` command, the RL Zoo bridge, the demo and the figures."""
