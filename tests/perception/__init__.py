"""Perception: the detector, the geometry from depth, training and its renders, the service."""
