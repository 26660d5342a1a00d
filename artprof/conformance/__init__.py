"""`artprof conformance`: checks that an executor behind the keys keeps the executor contract.

`probe` is what the checks stand on (the session, typed calls, a check's outcome); `checks` asks
the executor's keys and refuses it (readiness, state, map, replies against `schemas/`, error
replies), `acting` makes the robot act (actions, busy, opening, charging, fault injection),
`fetch` drives one task through the real knowledge base and planner, `suite` runs them in order
and writes the report. The contract is docs/executor-contract.md.
"""
