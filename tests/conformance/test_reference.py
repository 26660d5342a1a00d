"""The reference executor: small, on nothing of artprof but `schemas/`, a grid world that
keeps the contract, and a robot `artprof run --connect` drives."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from artprof.conformance.suite import SuiteOptions, lines, run_suite
from artprof.system.launcher import LaunchConfig
from core import zenoh_helper as zh
from examples import reference_executor
from examples.reference_executor import ActionError, Grid
from schemas import executor as ex
from schemas import perception as pc
from schemas.planner import RunRequest
from tests.helpers.processes import REPO, launched

SOURCE = REPO / "examples" / "reference_executor.py"
WORLD = REPO / "examples" / "grid_world.toml"


def test_it_imports_nothing_of_artprof_but_schemas() -> None:
    roots = set()
    for node in ast.walk(ast.parse(SOURCE.read_text())):
        if isinstance(node, ast.Import):
            roots |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            roots.add(node.module.split(".")[0])
    project = {"artprof", "services", "simulator", "bench", "tests", "examples"}
    assert not roots & project
    assert {"schemas", "zenoh", "msgspec"} <= roots
    assert roots - {"schemas", "zenoh", "msgspec"} <= set(sys.stdlib_module_names)


def test_it_is_one_file_of_at_most_250_lines() -> None:
    assert len(SOURCE.read_text().splitlines()) <= 250


@pytest.fixture(autouse=True)
def no_waiting(monkeypatch: pytest.MonkeyPatch) -> None:
    """The unit tests' world runs without the wall-clock pace of its actions."""
    monkeypatch.setattr(reference_executor, "SPEEDUP", 1e6)


def grid() -> Grid:
    return Grid(WORLD)


def test_a_closed_door_blocks_the_drive_until_it_is_opened() -> None:
    g = grid()
    with pytest.raises(ActionError) as err:
        g.navigate_to(ex.NavigateToRequest(target="living_desk"))
    assert err.value.args[0] == "no_path" and "kitchen_living_door" in err.value.args[1]
    g.navigate_to(ex.NavigateToRequest(target="kitchen_living_door"))
    assert g.at == (4, 1)  # beside the closed door, not in it
    g.open(ex.OpenRequest(place_id="kitchen_living_door"))
    g.navigate_to(ex.NavigateToRequest(target="living_desk"))
    assert (g.at, g.here, g.room_of(g.at)) == ((8, 2), "living_desk", "living_room")


def test_closed_storage_hides_and_withholds_what_is_in_it() -> None:
    g = grid()
    g.navigate_to(ex.NavigateToRequest(target="kitchen_pantry"))
    assert g.detect(pc.DetectRequest()).detections == []
    bread = g.obj_pos("bread_1")
    with pytest.raises(ActionError) as err:
        g.pick_up(ex.PickUpRequest(position_m=bread))
    assert err.value.args[0] == "not_open"
    g.open(ex.OpenRequest(place_id="kitchen_pantry"))
    seen = g.detect(pc.DetectRequest())
    assert [d.label for d in seen.detections] == ["Bread"]
    assert seen.observed_places == ["kitchen_pantry"]
    g.pick_up(ex.PickUpRequest(position_m=bread))
    with pytest.raises(ActionError) as err:
        g.open(ex.OpenRequest(place_id="kitchen_trash"))
    assert err.value.args[0] == "not_reachable"
    g.navigate_to(ex.NavigateToRequest(position_m=(1.4, 2.6, 0.8)))  # the table's cell
    g.put_down(ex.PutDownRequest(target="kitchen_table"))
    assert g.objects["bread_1"]["on"] == "kitchen_table"
    assert not g.state().gripper_holding


@pytest.fixture()
def reference_system(tmp_path: Path) -> Iterator[str]:
    """A router with a fresh reference executor as its only client (it has no reset)."""
    port = zh.free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    log = tmp_path / "executor.log"
    with zh.embedded_router(port), log.open("wb") as out:
        proc = subprocess.Popen(
            [sys.executable, str(SOURCE), "--connect", endpoint],
            stdout=out,
            stderr=subprocess.STDOUT,
        )
        try:
            with zh.open_session(zh.client_options(port)) as session:
                zh.wait_alive(session, "artprof", ["executor", "perception"], 30)
            yield endpoint
        finally:
            proc.terminate()
            proc.wait(timeout=10)
            if proc.returncode not in (0, -15):
                sys.stderr.write(Path(log).read_text())


BREAD_TO_THE_TABLE = RunRequest(
    task="PuttingSomethingSomewhere", object="Bread", place="kitchen_table"
)


@pytest.mark.integration
@pytest.mark.slow
def test_the_reference_executor_passes_the_conformance_suite(reference_system: str) -> None:
    options = SuiteOptions(connect=reference_system, run=BREAD_TO_THE_TABLE, action_timeout_s=30)
    report = run_suite(options)
    status = {check.name: check.status for check in report}
    for optional in ("reset", "inject_fault", "ground_truth", "charging"):  # it has no battery
        assert status.pop(optional) == "skip", lines(report)
    failed = [line for line in lines(report) if line.startswith("FAIL")]
    assert set(status.values()) == {"pass"}, failed
    fetch = next(check for check in report if check.name == "fetch")
    assert "started knowledge, planner" in fetch.detail
    assert "PickingUpAnObject(bread_1)" in fetch.detail
    assert fetch.detail.endswith("judged by the run's reply only")


@pytest.mark.integration
@pytest.mark.slow
def test_artprof_run_connect_drives_it_through_a_closed_door(
    reference_system: str, tmp_path: Path
) -> None:
    """Knowledge and planner joined to its router, then `artprof run --connect --load-map`
    as a user types it: the apple lies on the desk behind the closed door."""
    config = LaunchConfig(
        port=int(reference_system.rsplit(":", 1)[1]),
        router=False,
        services=["knowledge", "planner"],
        extra_args={"knowledge": ["--no-journal"]},
        log_dir=tmp_path / "logs",
    )
    with launched(config):
        run = subprocess.run(
            [str(Path(sys.executable).parent / "artprof"), "run", "--connect", reference_system,
             "--load-map", "--json", "--task", "PuttingSomethingSomewhere", "--object", "Apple",
             "--place", "kitchen_table"],
            capture_output=True, text=True, timeout=120, check=False,
        )  # fmt: skip
    summary = json.loads(run.stdout)
    assert summary["success"], run.stdout + run.stderr
    assert summary["scene"] == "grid_flat"
    steps = [(a["class"], a["target"] or a["object"]) for a in summary["actions"]]
    assert ("OpeningADoor", "kitchen_living_door") in steps
    assert steps[-1] == ("PuttingDownAnObject", "kitchen_table")
