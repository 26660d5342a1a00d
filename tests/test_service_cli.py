"""Service flags derived from config structs (`core/flags.py`), and the four services'
command lines built with it: defaults from the struct, one name per flag (an old name or an
abbreviation is a usage error). No network."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import msgspec
import pytest

from core import zenoh_helper as zh
from core.flags import ByHand, ServiceCli, add_config_arguments, field_docs, flag_name
from schemas.common import DEFAULT_PREFIX
from services.executor import __main__ as executor_main
from services.executor.service import ExecutorConfig
from services.knowledge import __main__ as knowledge_main
from services.knowledge.service import KnowledgeConfig
from services.perception import __main__ as perception_main
from services.perception.service import PerceptionConfig
from services.planner import __main__ as planner_main
from services.planner.service import PlannerConfig
from simulator.scene import scene_path


class Sample(msgspec.Struct, forbid_unknown_fields=True):
    """A small config of every kind of field."""

    zenoh: zh.ZenohOptions = msgspec.field(default_factory=zh.ZenohOptions)
    """How to join the Zenoh network."""
    detect_timeout_s: float = 3.0
    """How long a detect
    may take."""
    stream_rate_hz: float = 2.0
    """Batches per second; 100% of them when 0."""
    threads: int = 2
    """CPU threads."""
    backend: str = "torch"
    """Detector backend."""
    subscribe: bool = True
    """Listen to the streams."""
    model_path: str | None = None
    """Weights file."""
    ontology_paths: list[str] = msgspec.field(default_factory=lambda: ["base.owl"])
    """Extra OWL files."""
    start_xy_m: tuple[float, float] = (0.0, 0.0)
    """Where the robot starts (mapped by hand)."""


def add_start(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--start", default=None, help="X,Y of the start")


def start_value(ns: argparse.Namespace, _parser: argparse.ArgumentParser) -> dict[str, Any]:
    if ns.start is None:
        return {}
    x, y = (float(v) for v in ns.start.split(","))
    return {"start_xy_m": (x, y)}


SAMPLE_CLI = ServiceCli(
    Sample,
    prog="sample",
    choices={"backend": ["torch", "onnx"]},
    by_hand=ByHand(["start_xy_m"], start_value, add_start),
)


def option_strings(parser: argparse.ArgumentParser) -> set[str]:
    return {name for action in parser._actions for name in action.option_strings}


# --------------------------------------------------------------------------- the helper


def test_flag_names_keep_the_units() -> None:
    assert flag_name("detect_timeout_s") == "--detect-timeout-s"
    assert flag_name("stream_rate_hz") == "--stream-rate-hz"
    names = option_strings(SAMPLE_CLI.parser())
    assert {"--detect-timeout-s", "--stream-rate-hz", "--threads", "--model-path"} <= names
    assert {"--ontology-paths", "--subscribe", "--no-subscribe", "--log-level"} <= names
    assert {"--mode", "--connect", "--listen", "--config", "--prefix"} <= names
    assert "--zenoh" not in names and "--start-xy-m" not in names


def test_no_flags_are_the_struct_defaults() -> None:
    assert SAMPLE_CLI.parse([]) == Sample()


def test_help_is_the_docstring_and_the_struct_default() -> None:
    assert field_docs(Sample)["detect_timeout_s"] == "How long a detect may take."
    text = " ".join(SAMPLE_CLI.parser().format_help().split())
    assert "How long a detect may take. (default: 3.0)" in text
    assert "Batches per second; 100% of them when 0. (default: 2.0)" in text
    assert "Listen to the streams. (default: True)" in text
    assert text.count("(default: True)") == 1
    assert "Extra OWL files. (default: base.owl)" in text


def test_values_of_each_kind() -> None:
    config = SAMPLE_CLI.parse(
        ["--detect-timeout-s", "1.5", "--threads", "4", "--model-path", "m.pt", "--no-subscribe"]
    )
    assert (config.detect_timeout_s, config.threads, config.model_path) == (1.5, 4, "m.pt")
    assert config.subscribe is False
    assert SAMPLE_CLI.parse(["--subscribe"]).subscribe is True


def test_a_list_is_repeatable_and_replaces_the_default() -> None:
    config = SAMPLE_CLI.parse(["--ontology-paths", "a.owl", "--ontology-paths", "b.owl"])
    assert config.ontology_paths == ["a.owl", "b.owl"]
    assert SAMPLE_CLI.parse([]).ontology_paths == ["base.owl"]


def test_one_name_per_flag_choices_and_a_field_mapped_by_hand() -> None:
    for old in (["--stream-rate", "5"], ["--no-listen-streams"]):
        with pytest.raises(SystemExit) as refused:
            SAMPLE_CLI.parse(old)
        assert refused.value.code == 2
    assert SAMPLE_CLI.parse(["--start", "1,2"]).start_xy_m == (1.0, 2.0)
    assert SAMPLE_CLI.parse(["--backend", "onnx"]).backend == "onnx"
    with pytest.raises(SystemExit) as exc:
        SAMPLE_CLI.parse(["--backend", "tflite"])
    assert exc.value.code == 2


def test_the_zenoh_field_takes_the_shared_flags() -> None:
    config = SAMPLE_CLI.parse(["--prefix", "artprof/r1", "--connect", "tcp/10.0.0.1:7447"])
    assert config.zenoh == zh.ZenohOptions(connect=["tcp/10.0.0.1:7447"], prefix="artprof/r1")


def test_a_bad_value_is_a_usage_error() -> None:
    with pytest.raises(SystemExit) as exc:
        SAMPLE_CLI.parse(["--threads", "two"])
    assert exc.value.code == 2


def test_a_field_with_no_flag_form_must_be_mapped_by_hand() -> None:
    with pytest.raises(TypeError, match=r"Sample\.start_xy_m"):
        add_config_arguments(argparse.ArgumentParser(), Sample)


def test_a_misspelt_field_name_is_refused() -> None:
    with pytest.raises(ValueError, match="no_such_field"):
        ServiceCli(Sample, prog="sample", choices={"no_such_field": ["x"]})


# --------------------------------------------------------------------------- the services


def test_planner_defaults_and_flags() -> None:
    assert planner_main.CLI.parse([]) == PlannerConfig()
    config = planner_main.CLI.parse(
        ["--query-timeout-s", "5", "--action-timeout-s", "60", "--service-wait-s", "30"]
    )
    assert (config.query_timeout_s, config.action_timeout_s, config.service_wait_s) == (5, 60, 30)


def test_perception_defaults_and_flags() -> None:
    assert perception_main.CLI.parse([]) == PerceptionConfig()
    config = perception_main.CLI.parse(
        [
            *["--backend", "onnx", "--model-path", "m.onnx", "--label-map-path", "m.json"],
            *["--threads", "1", "--score-threshold", "0.5", "--labels", "apple,plate"],
            *["--stream-rate-hz", "0", "--stream-camera", "overview_cam"],
            *["--fresh-timeout-s", "1.5"],
        ]
    )
    assert config == PerceptionConfig(
        backend="onnx",
        model_path="m.onnx",
        label_map_path="m.json",
        threads=1,
        score_threshold=0.5,
        labels=["apple", "plate"],
        stream_camera="overview_cam",
        stream_rate_hz=0.0,
        fresh_timeout_s=1.5,
    )
    new = perception_main.CLI.parse(["--stream-rate-hz", "4", "--fresh-timeout-s", "3"])
    assert (new.stream_rate_hz, new.fresh_timeout_s) == (4.0, 3.0)


def test_knowledge_defaults_and_flags(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path))
    journal = str(knowledge_main.default_journal_path(DEFAULT_PREFIX))
    assert journal == str(tmp_path / "artprof" / DEFAULT_PREFIX / "abox.jsonl")
    expected = msgspec.structs.replace(KnowledgeConfig(), journal_path=journal)
    assert knowledge_main.CLI.parse([]) == expected
    config = knowledge_main.CLI.parse(
        [
            *["--journal-path", "j.jsonl", "--journal-fsync", "--no-subscribe"],
            *["--ontology-paths", "a.owl"],
        ]
    )
    assert (config.journal_path, config.journal_fsync, config.subscribe) == ("j.jsonl", True, False)
    assert config.ontology_paths == ["a.owl"]
    assert knowledge_main.CLI.parse(["--no-journal"]).journal_path is None
    for old in ("--journal", "--fsync", "--ontology"):
        with pytest.raises(SystemExit):
            knowledge_main.CLI.parse([old, "x"])
    assert knowledge_main.CLI.parse(["--detect-timeout-s", "1"]).detect_timeout_s == 1.0


def test_executor_defaults_and_flags(tmp_path: Path) -> None:
    assert executor_main.CLI.parse([]) == ExecutorConfig(scene_file=str(scene_path(1)))
    config = executor_main.CLI.parse(
        [
            *["--scene", "2", "--seed", "3", "--frame-rate-hz", "0", "--state-rate-hz", "5"],
            *["--state-max-wall-hz", "0", "--viz-rate-hz", "1", "--viz-max-wall-hz", "2"],
            *["--frame-size", "80x60", "--realtime", "--no-ground-truth"],
        ]
    )
    assert config == ExecutorConfig(
        scene_file=str(scene_path(2)),
        seed=3,
        frame_rate_hz=0.0,
        state_rate_hz=5.0,
        state_max_wall_hz=0.0,
        viz_rate_hz=1.0,
        viz_max_wall_hz=2.0,
        frame_width=80,
        frame_height=60,
        realtime=True,
        ground_truth=False,
    )
    own = tmp_path / "room.toml"
    assert executor_main.CLI.parse(["--scene-file", str(own)]).scene_file == str(own)

    # the simulator's truth is served only when asked for (tests and evaluation)
    assert executor_main.CLI.parse([]).ground_truth is False
    assert executor_main.CLI.parse(["--ground-truth"]).ground_truth is True


@pytest.mark.parametrize(
    "argv",
    [
        ["--scene", "9"],
        ["--scene", "1", "--scene-file", "room.toml"],
        ["--frame-size", "80"],
    ],
)
def test_executor_usage_errors(argv: list[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        executor_main.CLI.parse(argv)
    assert exc.value.code == 2


def test_pyrobosim_defaults_and_flags() -> None:
    from services.pyrobosim import __main__ as pyrobosim_main
    from services.pyrobosim.mapping import DEFAULT_MAPPING, world_path
    from services.pyrobosim.service import PyRoboSimConfig

    world = str(world_path("test_world.yaml"))
    assert pyrobosim_main.CLI.parse(["--world-file", "test_world.yaml"]) == PyRoboSimConfig(world)
    config = pyrobosim_main.CLI.parse(
        [
            *["--world-file", world, "--mapping-file", str(DEFAULT_MAPPING), "--seed", "2"],
            *["--state-rate-hz", "1", "--no-ground-truth"],
        ]
    )
    assert config == PyRoboSimConfig(world, seed=2, state_rate_hz=1.0, ground_truth=False)
    with pytest.raises(SystemExit):
        pyrobosim_main.CLI.parse([])


@pytest.mark.parametrize("module", [planner_main, perception_main, knowledge_main, executor_main])
def test_every_service_help_renders(module: Any) -> None:
    text = module.CLI.parser().format_help()
    assert "--log-level" in text and "--prefix" in text and "(default: " in text
