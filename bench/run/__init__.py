"""Whole runs: wall time per scene, where it went, and what a Rerun recording costs."""
