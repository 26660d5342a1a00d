"""The bottom layer of artprof: what every service, the simulator and the command line share.

`errors` (the error replies), `zenoh_helper` (sessions, queryables, the request/reply helpers),
`service_base` (a service's life: start, ready, close), `flags` (a service's command line,
derived from its config struct) and `frames` (an RGB-D frame in memory). Nothing here imports
the project but `schemas`; the layer contract is `tests/test_layers.py` and
`docs/architecture.md`.
"""
