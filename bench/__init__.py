"""Benchmarks: one script per concern, each printing ratios against a baseline run beside it;
`all.py` runs them all, `table.py` writes the tables of `docs/benchmarks.md` from their results.
"""
