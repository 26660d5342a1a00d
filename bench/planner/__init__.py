"""Executed actions against a full-knowledge optimum (pyperplan) on the four scenes."""
