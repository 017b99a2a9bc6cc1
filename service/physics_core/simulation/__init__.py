"""Ground truth: the simulated robot, fault injection and the validator."""
