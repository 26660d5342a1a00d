"""`artprof perception ...`: train, evaluate and export the detector (a typer app to mount)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from services.perception.detector import DEFAULT_WEIGHTS

app = typer.Typer(
    help="Perception tools: train, evaluate and export the detector.", no_args_is_help=True
)


FLAGS_OF_A_CONFIG: dict[str, Any] = {
    "allow_extra_args": True,
    "ignore_unknown_options": True,
}
"""A command whose flags are its config struct's fields: typer passes every argument (`--help`
too) to the module's parser, derived from the struct by `core.flags`."""


@app.command(context_settings=FLAGS_OF_A_CONFIG, add_help_option=False)
def train(ctx: typer.Context) -> None:
    """Render a randomised dataset and train the CenterNet: a flag per TrainConfig field.

    `--help` lists them. The defaults are the committed weights' first stage (which saw no
    camera model: `--sensor '{"enabled": false}'`); their JSON's `rebuild` is the last stage's
    command.
    """
    from services.perception import train as tr

    raise typer.Exit(tr.main(ctx.args))


@app.command("eval", context_settings=FLAGS_OF_A_CONFIG, add_help_option=False)
def evaluate(ctx: typer.Context) -> None:
    """mAP@0.5, size and position errors, latency on held-out renders: a flag per EvalConfig field.

    `--help` lists them."""
    from services.perception import evaluate as ev

    raise typer.Exit(ev.main(ctx.args))


@app.command("export-onnx")
def export_onnx(
    out: Annotated[Path, typer.Argument(help="the .onnx file to write (label map beside it)")],
    weights: Annotated[Path, typer.Option()] = DEFAULT_WEIGHTS,
) -> None:
    """Export the torch detector to ONNX for the onnx backend (`--backend onnx --model-path
    OUT`)."""
    from services.perception.detector import TorchDetector
    from services.perception.detector import export_onnx as export

    export(TorchDetector(weights), out)
    typer.echo(f"wrote {out} and {out.with_suffix('.json')}")


def main() -> None:
    app()


if __name__ == "__main__":
    main()
