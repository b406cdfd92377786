"""The paper's experiments that are not an agent's training run (the reactor's Figure 1)."""
