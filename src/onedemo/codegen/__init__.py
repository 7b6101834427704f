"""Robot code generation: one backend per module (Doosan DRL, URScript)."""
