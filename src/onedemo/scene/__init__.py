"""The scene: nodes, the semantic network G_k, its predicates and the update function h."""
