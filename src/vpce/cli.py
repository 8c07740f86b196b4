"""`vpce` command line: the paper's deployment stage (Fig. pipeline (b)) on new images, and
exports of the workflow's files (`export-nwb`, `export-dataset`).

    vpce encode --cells results/seed1/open/cells/cnn_k100.parquet IMAGE... -o out.parquet

runs the feature pipeline recorded in the cells file on each image and writes the
place-cell activations. Images must be 8-bit RGB of the size the cells were formed on;
`--resize` resizes other sizes (cv2.INTER_AREA) and `--drop-alpha` discards an alpha
channel (no compositing). Anything else is refused with a message naming the file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from vpce.encoding.place_cells import cells_from_table
from vpce.io import ImageInputError, load_image, read_metadata, vector_table, write_table

IMAGE_FIELD = pa.field("image", pa.string())  # activations of new images are keyed by their path


def recorded_extractor(cells_metadata: dict, threads: int | None):
    """The extractor the cells' features were computed with, pinned to what was actually used.

    `threads` None: the CPU threads the features were computed with. torch's float32
    convolutions sum in an order that depends on the thread count, so another count changes
    the activations in their last bits (about 1e-6, measured on the smoke run); ONNX
    Runtime's did not change with 1 or 2 threads (tested)."""
    from vpce.encoding.features import make_extractor

    features = cells_metadata["features"]
    options = dict(features["options"])
    used = features["extractor"]
    if features["method"] == "cnn":
        options["backbone"] = used["backbone"]
        options["precision"] = used["precision"]
        options["runtime"] = used.get("runtime", "torch")  # files from before ONNX Runtime: torch
        if options["runtime"] == "onnxruntime":
            options["device"] = "cpu"  # ONNX Runtime ran on the CPU, also where a GPU is free now
    if threads is None:
        threads = int(used.get("threads", 1))
    return make_extractor(features["method"], options, threads=threads)


def encode_images(
    cells_file: Path, images: list[Path], resize: bool, drop_alpha: bool, threads: int | None
) -> pa.Table:
    cells_table = pq.read_table(cells_file)
    model = cells_from_table(cells_table)
    metadata_of_cells = read_metadata(cells_file)
    camera = metadata_of_cells["observations"]
    size = (camera["width"], camera["height"])
    pixels = np.stack([load_image(path, size, resize, drop_alpha) for path in images])
    features = recorded_extractor(metadata_of_cells, threads).transform(pixels)
    metadata = {"kind": "activations", "cells_file": str(cells_file), "n_cells": int(model.n_cells)}
    if "model" in metadata_of_cells:
        metadata["model"] = metadata_of_cells["model"]
    return vector_table([str(p) for p in images], "activation", model.transform(features), metadata, IMAGE_FIELD)


def file_kind(path: Path) -> str:
    """The `kind` a Parquet file's vpce metadata records, or why it has none."""
    try:
        return str(read_metadata(path).get("kind"))
    except (OSError, ValueError, pa.ArrowException) as error:
        first_line = str(error).splitlines()[0][:200] if str(error) else type(error).__name__
        return f"not a vpce Parquet file ({first_line})"


def check_file_kind(parser: argparse.ArgumentParser, option: str, path: Path, kind: str) -> None:
    if not path.is_file():
        parser.error(f"{option} {path}: no such file")
    found = file_kind(path)
    if found != kind:
        parser.error(f"{option} {path}: a {kind} file of the workflow (kind '{kind}') is needed; this is {found}")


def check_output(parser: argparse.ArgumentParser, output: Path, inputs: list[Path]) -> None:
    if output.is_dir():
        parser.error(f"-o {output}: is a directory; give a file name")
    for source in inputs:
        if source.resolve() == output.resolve():
            parser.error(f"-o {output}: is an input ({source}); it would be overwritten")


def check_arguments(parser: argparse.ArgumentParser, args) -> None:
    """Refuse, before any work, what would fail late or destroy an input."""
    if args.command == "export-dataset":
        check_file_kind(parser, "--observations", args.observations, "observations")
        if args.images.exists() and (not args.images.is_dir() or any(args.images.iterdir())):
            parser.error(f"--images {args.images}: exists and is not an empty folder; give a new folder")
        check_output(parser, args.poses, [args.observations])
        if args.poses.suffix != ".csv":
            parser.error(f"--poses {args.poses}: the poses table is written as CSV; its name ends in .csv")
        return
    check_file_kind(parser, "--cells", args.cells, "cells")
    if args.command == "export-nwb":
        check_file_kind(parser, "--observations", args.observations, "observations")
        check_file_kind(parser, "--features", args.features, "features")
        check_output(parser, args.output, [args.cells, args.observations, args.features])
        if args.output.suffix != ".nwb":
            parser.error(f"-o {args.output}: an NWB file name ends in .nwb")
        return
    if args.threads is not None and args.threads < 1:
        parser.error(f"--threads {args.threads}: must be at least 1")
    check_output(parser, args.output, [args.cells, *args.images])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="vpce", description="Visual Place Cell Encoding tools.")
    commands = parser.add_subparsers(dest="command", required=True)
    encode = commands.add_parser("encode", help="place-cell activations of new images")
    encode.add_argument("--cells", required=True, type=Path, help="a cells Parquet file of the workflow")
    encode.add_argument("images", nargs="+", type=Path, help="image files (PNG, JPEG, ...)")
    encode.add_argument("-o", "--output", required=True, type=Path, help="output Parquet file")
    encode.add_argument("--resize", action="store_true", help="resize images to the formation camera size")
    encode.add_argument("--drop-alpha", action="store_true", help="discard an alpha channel")
    encode.add_argument(
        "--threads",
        type=int,
        default=None,
        help="CPU threads for the CNN (default: those its features were computed with)",
    )
    nwb = commands.add_parser("export-nwb", help="one fitted model with its walk as an NWB file")
    nwb.add_argument("--cells", required=True, type=Path, help="a cells Parquet file of the workflow")
    nwb.add_argument("--observations", required=True, type=Path, help="the observations of the cells' arena")
    nwb.add_argument("--features", required=True, type=Path, help="their features, of the cells' pipeline")
    nwb.add_argument("-o", "--output", required=True, type=Path, help="output .nwb file")
    dataset = commands.add_parser(
        "export-dataset", help="a walk as a recording: PNG images and a poses CSV, for `datasets`"
    )
    dataset.add_argument("--observations", required=True, type=Path, help="an observations file of the workflow")
    dataset.add_argument("--images", required=True, type=Path, help="a new folder for the images")
    dataset.add_argument("--poses", required=True, type=Path, help="the poses CSV to write")
    args = parser.parse_args(argv)
    check_arguments(parser, args)
    if args.command == "export-dataset":
        from vpce.steps.datasets import export_recording

        n_images = export_recording(str(args.observations), args.images, args.poses)
        print(f"wrote {n_images} images to {args.images} and their poses to {args.poses}")
        return 0
    if args.command == "export-nwb":
        from vpce.steps.export import export_nwb

        try:
            export_nwb(str(args.observations), str(args.features), str(args.cells), str(args.output))
        except (ValueError, KeyError) as error:  # KeyError: metadata of an older vpce
            print(f"vpce export-nwb: {error}", file=sys.stderr)
            return 2
        print(f"wrote {args.output}")
        return 0
    try:
        table = encode_images(args.cells, args.images, args.resize, args.drop_alpha, args.threads)
    except ImageInputError as error:
        print(f"vpce encode: {error}", file=sys.stderr)
        return 2
    write_table(args.output, table)
    print(
        f"wrote {table.num_rows} activation rows of {table.schema.field('activation').type.list_size} cells "
        f"to {args.output}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
