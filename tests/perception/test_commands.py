"""`artprof perception train` and `artprof perception eval`: one flag per field of their config
structs (TrainConfig, EvalConfig), derived by `core.flags`, each reaching the config."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import msgspec
import pytest
from typer.testing import CliRunner

from core.flags import field_docs, flag_name
from services.perception import dataset, evaluate, train
from services.perception.cli import app
from services.perception.detector import DEFAULT_WEIGHTS
from simulator.sensor import SensorModel


def _flags(parser_help: str, config_type: type[msgspec.Struct]) -> list[str]:
    """The fields of `config_type` whose flag or docstring the help leaves out."""
    words = " ".join(parser_help.split())
    return [
        name
        for name in config_type.__struct_fields__
        if flag_name(name) not in parser_help
        or " ".join(field_docs(config_type)[name].split()) not in words
    ]


def test_every_field_of_both_configs_has_a_flag_with_its_docstring() -> None:
    runner = CliRunner()
    for command, config_type in (("train", train.TrainConfig), ("eval", evaluate.EvalConfig)):
        result = runner.invoke(app, [command, "--help"], terminal_width=100)
        assert result.exit_code == 0, result.output
        assert _flags(result.output, config_type) == [], command
        assert f"artprof perception {command}" in result.output


def test_train_flags_reach_the_config(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    seen: list[tuple[train.TrainConfig, Path, Path | None]] = []

    def fake_train(
        config: train.TrainConfig, out: Path, cache_dir: Path | None = None
    ) -> dict[str, object]:
        seen.append((config, out, cache_dir))
        return {"parameters": 0, "render_s": 0.0, "train_s": 0.0}

    monkeypatch.setattr(train, "train", fake_train)
    out, cache = tmp_path / "w.pt", tmp_path / "cache"
    argv = ["train", "--seed", "5", "--lr", "0.01", "--init-from", "a.pt", "--scale-max", "1.2"]
    argv += ["--widths", "8", "16", "--sensor", '{"enabled": false}', "--threads", "1"]
    result = CliRunner().invoke(app, [*argv, "--out", str(out), "--cache", str(cache)])
    assert result.exit_code == 0, result.output
    expected = train.TrainConfig(
        seed=5,
        lr=0.01,
        init_from="a.pt",
        scale_max=1.2,
        widths=(8, 16),
        sensor=SensorModel(enabled=False),
        threads=1,
    )
    assert seen == [(expected, out, cache)]
    assert train.parse([]) == (train.TrainConfig(), DEFAULT_WEIGHTS, dataset.DEFAULT_CACHE)


def test_a_malformed_camera_model_is_a_usage_error() -> None:
    with pytest.raises(SystemExit) as exit_info:
        train.parse(["--sensor", '{"exposure": 1}'])
    assert exit_info.value.code == 2


def test_the_rebuild_command_sets_every_field_it_states() -> None:
    changed = train.TrainConfig(
        seed=4,
        images=10,
        epochs=2,
        batch=8,
        lr=0.002,
        width_px=160,
        height_px=120,
        crop_width_px=96,
        crop_height_px=72,
        object_crop_p=0.5,
        scale_min=0.9,
        scale_max=1.1,
        widths=(8, 16, 32, 64, 96),
        head_width=16,
        init_from="some weights.pt",
        redbot_share=0.4,
        sensor=SensorModel(rgb_noise_sigma=1.0),
    )
    for config in (train.TrainConfig(), changed):
        words = shlex.split(train.rebuild_command(config))
        assert words[:4] == ["MUJOCO_GL=egl", "artprof", "perception", "train"]
        parsed, _, _ = train.parse(words[4:])
        # threads is never stated: it changes the speed, not the weights
        assert parsed == msgspec.structs.replace(config, threads=train.TrainConfig().threads)


def test_the_committed_weights_record_the_command_that_rebuilds_them() -> None:
    meta = json.loads(DEFAULT_WEIGHTS.with_suffix(".json").read_text())
    config = msgspec.convert(meta["train"], train.TrainConfig)
    assert meta["rebuild"] == train.rebuild_command(config)
    assert meta["rebuild"].startswith("MUJOCO_GL=egl artprof perception train --seed 3")


def test_eval_flags_reach_the_config(monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[evaluate.EvalConfig] = []

    def fake_run(config: evaluate.EvalConfig) -> list[tuple[int, evaluate.Report]]:
        seen.append(config)
        return []

    monkeypatch.setattr(evaluate, "run", fake_run)
    argv = ["eval", "--robot", "redbot", "--sets", "2", "--frames", "10", "--exact-camera"]
    result = CliRunner().invoke(app, [*argv, "--weights", "w.pt", "--write", "--seed", "7"])
    assert result.exit_code == 0, result.output
    assert seen == [
        evaluate.EvalConfig(
            weights="w.pt",
            seed=7,
            frames=10,
            sets=2,
            exact_camera=True,
            robot="redbot",
            write=True,
        )
    ]
    assert evaluate.parse([]) == evaluate.EvalConfig()
    with pytest.raises(SystemExit):
        evaluate.parse(["--robot", "nobody"])  # the catalog's robots only
