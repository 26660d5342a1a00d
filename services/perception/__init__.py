"""Perception: a small CenterNet detector on RGB plus RGB-D geometry, served on Zenoh."""
