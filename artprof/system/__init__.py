"""Running the whole system: `launcher` starts the router and the four services as processes and
awaits their readiness (`artprof up`), `runner` runs one task with a recording (`artprof run`),
`experiment1` runs the paper's Experiment 1 (`artprof experiment1`)."""
