"""The router config of `deploy/zenoh/` enforces its logins and access control.

The embedded router (a Python router session, as `artprof up` runs it) loads the committed
`deploy/zenoh/router.json5` with only its listen port changed; a real executor
(`python -m services.executor --scene 1 --config deploy/zenoh/executor.json5`) logs in as
"executor"; every other client logs in with the committed config of its user.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import msgspec
import pytest
import zenoh

from artprof.system.launcher import LaunchConfig, Launcher
from core import zenoh_helper as zh
from schemas import executor as ex
from schemas import viz
from schemas.common import full_key
from tests.helpers.deploy import (
    REPO,
    ZENOH_CONFIGS,
    client_config_path,
    open_client,
    run_zenoh_cli,
    zenoh_cli,
)
from tests.helpers.processes import launched, wait_until

pytestmark = pytest.mark.integration

PREFIX = "artprof"
REFUSED_TIMEOUT_S = 2.0
"""How long a refused query waits for the reply that must never come."""
NOT_PLANNER = ("knowledge", "perception", "executor", "operator")


@pytest.fixture(scope="module")
def secured(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Launcher]:
    config = LaunchConfig(
        port=zh.free_port(),
        prefix=PREFIX,
        services=["executor"],
        extra_args={
            "executor": [
                *("--scene", "1", "--frame-size", "80x60", "--frame-rate-hz", "5"),
                "--ground-truth",  # served here only to show the router keeps it from services
            ]
        },
        log_dir=tmp_path_factory.mktemp("acl") / "logs",
        router_config=ZENOH_CONFIGS / "router.json5",
        client_config=client_config_path("operator"),
        service_configs={"executor": client_config_path("executor")},
    )
    with pytest.MonkeyPatch.context() as mp:
        # The router reads deploy/zenoh/users.txt relative to where it starts, as zenohd does.
        mp.chdir(REPO)
        with launched(config) as launcher:
            yield launcher


def snapshot(launcher: Launcher) -> ex.WorldState:
    assert launcher.session is not None
    return zh.call(
        launcher.session, full_key(PREFIX, ex.SNAPSHOT_KEY), ex.SnapshotRequest(), ex.WorldState, 10
    )


@pytest.mark.parametrize(
    ("user", "password"), [(None, None), ("planner", "not-the-password"), ("operator", "")]
)
def test_a_client_without_a_valid_login_gets_no_session(
    secured: Launcher, user: str | None, password: str | None
) -> None:
    with pytest.raises(zenoh.ZError):
        open_client(secured.config.port, user, password).close()


def test_only_the_planner_may_call_an_action(secured: Launcher) -> None:
    navigate = full_key(PREFIX, ex.NAVIGATE_TO_KEY)
    before = snapshot(secured)
    for user in NOT_PLANNER:
        with open_client(secured.config.port, user) as session:
            with pytest.raises(zh.NoReplyError):
                zh.call(
                    session,
                    navigate,
                    ex.NavigateToRequest(target="plate_1"),
                    ex.ActionResult,
                    REFUSED_TIMEOUT_S,
                )
            # Nor does a wildcard selector reach the actions.
            wildcard = full_key(PREFIX, "executor/action/*")
            assert list(session.get(wildcard, timeout=REFUSED_TIMEOUT_S)) == [], user
    after = snapshot(secured)
    assert not after.busy
    assert math.dist((before.base_x_m, before.base_y_m), (after.base_x_m, after.base_y_m)) < 0.01

    with open_client(secured.config.port, "planner") as session:
        result = zh.call(
            session, navigate, ex.NavigateToRequest(target="plate_1"), ex.ActionResult, 60
        )
    assert result.success, result
    moved = snapshot(secured)
    assert math.dist((after.base_x_m, after.base_y_m), (moved.base_x_m, moved.base_y_m)) > 0.3


def test_reset_and_fault_injection_are_the_operators(secured: Launcher) -> None:
    key = full_key(PREFIX, ex.INJECT_FAULT_KEY)
    request = ex.InjectFaultRequest(action="open_drawer", reason="acl test")
    with open_client(secured.config.port, "planner") as session, pytest.raises(zh.NoReplyError):
        zh.call(session, key, request, ex.InjectFaultReply, REFUSED_TIMEOUT_S)
    assert secured.session is not None  # logged in as the operator
    reply = zh.call(secured.session, key, request, ex.InjectFaultReply, 10)
    assert reply.armed.get("open_drawer") == "acl test"


def test_the_ground_truth_is_refused_to_every_service_login(secured: Launcher) -> None:
    key = full_key(PREFIX, ex.GROUND_TRUTH_KEY)
    for user in ("knowledge", "perception", "planner", "executor"):
        with open_client(secured.config.port, user) as session, pytest.raises(zh.NoReplyError):
            zh.call(session, key, ex.GroundTruthRequest(), ex.GroundTruth, REFUSED_TIMEOUT_S)
    assert secured.session is not None  # the operator (evaluation) may read it
    truth = zh.call(secured.session, key, ex.GroundTruthRequest(), ex.GroundTruth, 10)
    assert "apple_1" in truth.objects


def test_the_viewer_geometry_is_the_operators_not_a_services(secured: Launcher) -> None:
    key = full_key(PREFIX, viz.VIZ_GEOMETRY_KEY)
    for user in ("knowledge", "perception", "planner"):
        with open_client(secured.config.port, user) as session, pytest.raises(zh.NoReplyError):
            zh.call(session, key, viz.VizGeometryRequest(), viz.SceneGeometry, REFUSED_TIMEOUT_S)
    assert secured.session is not None  # logged in as the operator (the recorder's login)
    geometry = zh.call(secured.session, key, viz.VizGeometryRequest(), viz.SceneGeometry, 10)
    assert any(body.entity == "robot" for body in geometry.bodies)
    refused: list[zenoh.Sample] = []
    allowed: list[zenoh.Sample] = []
    with open_client(secured.config.port, "planner") as session:
        sub = session.declare_subscriber(full_key(PREFIX, viz.VIZ_POSES_KEY), refused.append)
        seen = secured.session.declare_subscriber(
            full_key(PREFIX, viz.VIZ_POSES_KEY), allowed.append
        )
        # declared after the planner's: five poses here would have reached the planner too
        assert wait_until(lambda: len(allowed) >= 5), "no poses from the executor"
        sub.undeclare()
        seen.undeclare()
    assert refused == []


def test_only_the_executor_publishes_frames(secured: Launcher) -> None:
    assert secured.session is not None
    frames: list[tuple[str, bytes]] = []
    probes: list[bytes] = []
    frame_sub = secured.session.declare_subscriber(
        full_key(PREFIX, "executor/frames/**"),
        lambda s: frames.append((str(s.key_expr), s.payload.to_bytes())),
    )
    probe_key = full_key(PREFIX, "perception/acl_probe")
    probe_sub = secured.session.declare_subscriber(
        probe_key, lambda s: probes.append(s.payload.to_bytes())
    )
    try:
        # The executor's own frames arrive: the subscriber is live and allowed.
        assert wait_until(lambda: len(frames) >= 2), "no frame from the executor"
        frame = msgspec.msgpack.decode(frames[-1][1], type=ex.CameraFrame)
        assert frame.camera in ("robot_cam", "overview_cam") and frame.width == 80

        forged_key = full_key(PREFIX, ex.frame_key("robot_cam"))
        for user in ("planner", "perception", "knowledge", "operator"):
            with open_client(secured.config.port, user) as session:
                # Each forged frame is followed by an allowed probe on the same session; the
                # router delivers one session's messages in order, so once the probe is here a
                # forged frame that had been let through would be here too.
                marker = f"forged by {user}".encode()

                def forge_then_probe(
                    session: zenoh.Session = session, marker: bytes = marker
                ) -> bool:
                    session.put(forged_key, marker)
                    session.put(probe_key, marker)
                    time.sleep(0.05)
                    return marker in probes

                assert wait_until(forge_then_probe), f"{user}'s session delivers nothing"
        assert [key for key, payload in frames if payload.startswith(b"forged")] == []
    finally:
        frame_sub.undeclare()
        probe_sub.undeclare()


def test_only_the_executor_may_serve_executor_keys(secured: Launcher) -> None:
    """A client with another login cannot pose as an executor (here of robot `artprof/r9`)."""
    prefix = "artprof/r9"
    with open_client(secured.config.port, "perception") as impostor:
        answered = impostor.declare_queryable(
            full_key(prefix, "perception/ping"), lambda q: q.reply(q.key_expr, b"{}")
        )
        posing = [
            impostor.declare_queryable(full_key(prefix, key), lambda q: q.reply(q.key_expr, b"{}"))
            for key in (ex.NAVIGATE_TO_KEY, ex.SNAPSHOT_KEY)
        ]
        try:
            assert secured.session is not None
            operator = secured.session
            # The allowed queryable is routed to: declarations have propagated.
            assert wait_until(
                lambda: bool(list(operator.get(full_key(prefix, "perception/ping"), timeout=1)))
            )
            assert list(operator.get(full_key(prefix, ex.SNAPSHOT_KEY), timeout=1)) == []
            with open_client(secured.config.port, "planner") as planner:
                replies = planner.get(full_key(prefix, ex.NAVIGATE_TO_KEY), timeout=1)
                assert list(replies) == []
        finally:
            answered.undeclare()
            for queryable in posing:
                queryable.undeclare()


def test_the_zenoh_cli_logs_in_with_the_operator_config(secured: Launcher) -> None:
    if zenoh_cli() is None:
        pytest.skip("zenoh-cli is not installed (pip install zenoh-cli)")
    port = secured.config.port
    proc = run_zenoh_cli(
        port, "get", "-s", full_key(PREFIX, ex.SNAPSHOT_KEY), "--decoder", "json", user="operator"
    )
    assert proc.returncode == 0, proc.stderr
    state = json.loads(proc.stdout.strip().splitlines()[-1])
    assert state["scene"] == "scene1"
    action = full_key(PREFIX, ex.NAVIGATE_TO_KEY) + "?target=box_1"
    proc = run_zenoh_cli(port, "get", "-s", action, "--decoder", "json", user="operator")
    assert proc.stdout.strip() == ""
    # Without a login the router closes the connection: no session, no reply.
    proc = run_zenoh_cli(port, "get", "-s", full_key(PREFIX, ex.SNAPSHOT_KEY), "--decoder", "json")
    assert proc.returncode != 0 and '"scene"' not in proc.stdout


def test_routers_linked_site_to_site_keep_the_rules() -> None:
    """Router B (another site) links to router A with the same file; B's clients get A's
    services as their own rules allow: the planner on B is served by the executor on A."""
    port_a, port_b = zh.free_port(), zh.free_port()

    def router(port: int, zid: str, connect: list[str]) -> zenoh.Session:
        options = zh.router_options(port, config_path=str(ZENOH_CONFIGS / "router.json5"))
        options.connect = connect
        config = zh.make_config(options)
        config.insert_json5("id", json.dumps(zid))
        users = ZENOH_CONFIGS / "users.txt"
        config.insert_json5("transport/auth/usrpwd/dictionary_file", json.dumps(str(users)))
        return zenoh.open(config)

    navigate = full_key(PREFIX, ex.NAVIGATE_TO_KEY)
    with (
        router(port_a, "a1", []) as _a,
        router(port_b, "b1", [f"tcp/127.0.0.1:{port_a}"]) as _b,
        open_client(port_a, "executor") as executor,
    ):
        # A stand-in for the executor's action queryable, logged in as "executor" on router A.
        served = executor.declare_queryable(navigate, lambda q: q.reply(q.key_expr, b'"ok"'))
        try:
            with open_client(port_b, "planner") as planner:
                assert wait_until(lambda: bool(list(planner.get(navigate, timeout=1))))
            with open_client(port_b, "perception") as other:
                assert list(other.get(navigate, timeout=REFUSED_TIMEOUT_S)) == []
        finally:
            served.undeclare()


def test_tls_links_with_the_certificates_the_script_makes(tmp_path: Path) -> None:
    """docs/deploy.md's TLS recipe: make-tls-certs.sh, then the tls block in each config."""
    if shutil.which("openssl") is None:
        pytest.skip("openssl is not installed")
    certs = tmp_path / "tls"
    subprocess.run(
        ["bash", str(ZENOH_CONFIGS / "make-tls-certs.sh"), str(certs), "127.0.0.1", "localhost"],
        check=True,
        capture_output=True,
        timeout=120,
    )
    port = zh.free_port()
    endpoint = f"tls/127.0.0.1:{port}"
    config = zenoh.Config.from_file(str(ZENOH_CONFIGS / "router.json5"))
    config.insert_json5("listen/endpoints", json.dumps([endpoint]))
    users = str(ZENOH_CONFIGS / "users.txt")
    config.insert_json5("transport/auth/usrpwd/dictionary_file", json.dumps(users))
    config.insert_json5(
        "transport/link/tls",
        json.dumps(
            {
                "listen_certificate": str(certs / "router.pem"),
                "listen_private_key": str(certs / "router-key.pem"),
            }
        ),
    )

    def client(user: str, trust_ca: bool) -> zenoh.Session:
        conf = zenoh.Config.from_file(str(client_config_path(user)))
        conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
        if trust_ca:
            ca = json.dumps(str(certs / "ca.pem"))
            conf.insert_json5("transport/link/tls/root_ca_certificate", ca)
        return zenoh.open(conf)

    navigate = full_key(PREFIX, ex.NAVIGATE_TO_KEY)
    with zenoh.open(config), client("executor", trust_ca=True) as executor:
        served = executor.declare_queryable(navigate, lambda q: q.reply(q.key_expr, b'"ok"'))
        try:
            with client("planner", trust_ca=True) as planner:
                assert wait_until(lambda: bool(list(planner.get(navigate, timeout=1))))
            with client("perception", trust_ca=True) as other:
                assert list(other.get(navigate, timeout=REFUSED_TIMEOUT_S)) == []
            # A client that does not trust the project's CA does not connect at all.
            with pytest.raises(zenoh.ZError):
                client("planner", trust_ca=False).close()
        finally:
            served.undeclare()
