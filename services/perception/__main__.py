"""`python -m services.perception`: run the perception service until interrupted."""

from __future__ import annotations

import argparse
import sys

from artprof import zenoh_helper as zh
from services.perception.service import PerceptionConfig, PerceptionService


def parse_args(argv: list[str] | None = None) -> PerceptionConfig:
    d = PerceptionConfig()
    parser = argparse.ArgumentParser(prog="python -m services.perception", description=__doc__)
    zh.add_zenoh_arguments(parser)
    parser.add_argument("--backend", default=d.backend, choices=["torch", "onnx"])
    parser.add_argument("--model", default=None, help="weights .pt or .onnx (default: committed)")
    parser.add_argument("--label-map", default=None, help="JSON label map of an ONNX model")
    parser.add_argument("--threads", type=int, default=d.threads, help="detector CPU threads")
    parser.add_argument("--score-threshold", type=float, default=d.score_threshold)
    parser.add_argument(
        "--labels", default=None, help="comma-separated labels to report (default: all)"
    )
    parser.add_argument(
        "--stream-rate", type=float, default=d.stream_rate_hz, help="detections/s; 0: off"
    )
    parser.add_argument("--stream-camera", default=d.stream_camera)
    parser.add_argument("--fresh-timeout", type=float, default=d.fresh_timeout_s)
    parser.add_argument("--log-level", default="INFO")
    ns = parser.parse_args(argv)
    zh.configure_logging(ns.log_level)
    return PerceptionConfig(
        zenoh=zh.options_from_args(ns),
        backend=ns.backend,
        model_path=ns.model,
        label_map_path=ns.label_map,
        threads=ns.threads,
        score_threshold=ns.score_threshold,
        labels=ns.labels.split(",") if ns.labels else None,
        stream_camera=ns.stream_camera,
        stream_rate_hz=ns.stream_rate,
        fresh_timeout_s=ns.fresh_timeout,
    )


def main(argv: list[str] | None = None) -> int:
    config = parse_args(argv)
    return zh.serve_until_signalled(PerceptionService(config), "perception service")


if __name__ == "__main__":
    sys.exit(main())
