"""`artprof conformance`: checks that an executor behind the keys keeps the executor contract.

`checks` probes the executor's keys (replies against `schemas/`, error replies, busy, state,
readiness), `fetch` drives one task through the real knowledge base and planner, `suite` runs
them in order and writes the report. The contract is docs/executor-contract.md.
"""
