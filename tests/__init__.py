"""The project's tests: the fast lane (unit) and the slow and integration tests; shared code in
`tests/helpers/`.
"""
