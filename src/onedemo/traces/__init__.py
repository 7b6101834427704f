"""One-shot action models from symbolic trajectories (AMLGym format), learned through the demonstration core."""
