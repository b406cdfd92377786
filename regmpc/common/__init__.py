"""The floor every other part stands on: buffers, saved files, known rewards, settings and the
agent's per-episode reporting. It imports nothing of regmpc above it."""
