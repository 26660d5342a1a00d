"""Unit tests of `artprof/`: the Zenoh helper, the command line's pieces, the recorder's helpers."""
