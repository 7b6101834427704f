"""Skills: what a demonstrated segment meant (Π sets, conditions, parameters, frame) and its motion."""
