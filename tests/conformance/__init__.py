"""Tests of the executor conformance suite and the reference executor."""
