"""`artprof perception ...`: train, evaluate and export the detector (a typer app to mount)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from services.perception.detector import DEFAULT_WEIGHTS

app = typer.Typer(
    help="Perception tools: train, evaluate and export the detector.", no_args_is_help=True
)


@app.command()
def train(
    seed: Annotated[int, typer.Option(help="dataset and initialisation seed")] = 1,
    images: Annotated[int, typer.Option(help="training renders")] = 6000,
    epochs: Annotated[int, typer.Option()] = 30,
    threads: Annotated[int, typer.Option(help="torch CPU threads and render processes")] = 2,
    out: Annotated[
        Path, typer.Option(help="weights file (.pt; .json beside it)")
    ] = DEFAULT_WEIGHTS,
) -> None:
    """Render a randomised dataset and train the CenterNet from scratch (progress bars).

    The defaults are the recipe of the committed weights.
    """
    from services.perception import train as tr

    config = tr.TrainConfig(seed=seed, images=images, epochs=epochs, threads=threads)
    meta = tr.train(config, out, tr.DEFAULT_CACHE)
    typer.echo(
        f"wrote {out} ({meta['parameters']} parameters, render {meta['render_s']} s, "
        f"train {meta['train_s']} s)"
    )


@app.command("eval")
def evaluate(
    weights: Annotated[Path, typer.Option()] = DEFAULT_WEIGHTS,
    seed: Annotated[int, typer.Option(help="first held-out seed")] = 1000,
    frames: Annotated[int, typer.Option(help="held-out renders")] = 1000,
    sets: Annotated[int, typer.Option(help="held-out sets (seeds 1000, 2000, ...)")] = 1,
    threads: Annotated[int, typer.Option()] = 2,
    write: Annotated[bool, typer.Option(help="store the figures in the weights' JSON")] = False,
) -> None:
    """mAP@0.5 per class, size and position errors, latency on held-out renders."""
    from services.perception import evaluate as ev

    args = ["--weights", str(weights), "--seed", str(seed), "--frames", str(frames)]
    args += ["--sets", str(sets)]
    args += ["--threads", str(threads)] + (["--write"] if write else [])
    raise typer.Exit(ev.main(args))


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
