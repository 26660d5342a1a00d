"""The dynamic planner (Algorithm 1) against a symbolic world; how it builds executor requests."""
