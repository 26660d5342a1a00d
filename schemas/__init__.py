"""Every wire message of artprof: one module per service's channels, keys beside their types."""
