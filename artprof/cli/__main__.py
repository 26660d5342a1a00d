"""`python -m artprof.cli`: the `artprof` command."""

from artprof.cli.app import main

main()
