"""`python -m tests.helpers.netns_router CONFIG`: the embedded Zenoh router on its own host.

The router `artprof up` embeds (a Python session in router mode, opened by
`core.zenoh_helper.open_session`), with everything from CONFIG: its listen endpoints, TLS
files, logins and access control. A zenohd plugin section in it (REST) is inert here: plugins
need zenohd. Prints `router listening on ENDPOINTS` once it listens, and runs until SIGTERM;
zenoh's own warnings (`RUST_LOG`, `warn` by default) go to stderr.
"""

from __future__ import annotations

import sys

import zenoh

from core import zenoh_helper as zh

READY = "router listening on"


class Router:
    """A router session as a service: `start` opens it, `close` closes it."""

    def __init__(self, config_path: str) -> None:
        self.config_path = config_path
        self.options = zh.ZenohOptions(mode="router", connect=[], config_path=config_path)
        self.session: zenoh.Session | None = None

    def start(self) -> None:
        self.session = zh.open_session(self.options)
        listen = zenoh.Config.from_file(self.config_path).get_json("listen/endpoints")
        print(f"{READY} {listen}", flush=True)

    def close(self) -> None:
        if self.session is not None:
            self.session.close()
            self.session = None


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python -m tests.helpers.netns_router CONFIG", file=sys.stderr)
        return 2
    zh.configure_logging()
    zenoh.init_log_from_env_or("warn")  # zenoh's own warnings: a transport it closes, and why
    return zh.serve_until_signalled(Router(argv[0]), "router")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
