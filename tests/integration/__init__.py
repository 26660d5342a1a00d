"""End to end: the four services as real processes on a free loopback port; scenes, faults,
fuzzing, load.
"""
