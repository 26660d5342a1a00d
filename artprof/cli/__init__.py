"""The `artprof` command line (typer): `app` holds the commands and `main`; `client` the one-shot
Zenoh client (`ask`, `task`, `get`), `kb` the knowledge-base group, `view` the viewer command,
`errors` the one-line messages a failed command prints."""
