"""Demonstrations: the JSON Lines log and its segmentation into skills."""
