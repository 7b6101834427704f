"""Pictures for people: the semantic network, plots. Rendering is kept outside the model."""
