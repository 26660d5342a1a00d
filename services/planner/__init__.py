"""Planner service: dynamic task planning (paper 5.3, Algorithm 1) over the knowledge base."""
