"""Helpers shared by the verbs: common options, tables, JSON output."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys

from .._paths import cloud_suffix
from ..plausibility import SEGMENTATION_RULE

METHODS = ("supervoxel", "euclidean", "organized")
PLANE_METHODS = ("ransac", "organized", "none")


def add_common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=0, help="seed of every random step (default 0)")
    parser.add_argument("--json", metavar="PATH", help="also write the results as JSON to PATH")


#: Options naming a file a verb writes when its work is done (--json of every verb, explore's
#: and train's --out, the pictures), checked before the work starts.
OUTPUT_FILES = ("json", "out", "png", "plot")


def check_output_files(args) -> None:
    """ValueError for an output file that could not be written after minutes of work: its
    directory is missing or not writable, or the path is a directory."""
    for name in OUTPUT_FILES:
        path = getattr(args, name, None)
        if path is None:
            continue
        directory = os.path.dirname(os.path.abspath(path))
        if os.path.isdir(path):
            raise ValueError(f"--{name} '{path}' is a directory, not a file")
        if not os.path.isdir(directory):
            raise ValueError(f"--{name} '{path}': no directory '{directory}' to write it in")
        if not os.access(directory, os.W_OK):
            raise ValueError(f"--{name} '{path}': the directory '{directory}' is not writable")


def add_pipeline(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--method",
        choices=METHODS,
        default="supervoxel",
        help="object clustering (default supervoxel: VCCS + LCCP)",
    )
    parser.add_argument(
        "--plane-method",
        choices=PLANE_METHODS,
        default="ransac",
        help="plane removal (default ransac)",
    )
    parser.add_argument(
        "--voxel-size",
        type=float,
        default=0.0,
        metavar="M",
        help="voxel grid edge in metres before segmentation (default 0: none)",
    )
    parser.add_argument(
        "--max-planes",
        type=int,
        default=2,
        metavar="N",
        help="planes looked for (default 2); only those that hold the scene up are removed",
    )
    parser.add_argument(
        "--all-planes",
        action="store_true",
        help="remove every plane found, object faces too (PCL's classic pipeline)",
    )
    parser.add_argument(
        "--min-points",
        type=int,
        default=SEGMENTATION_RULE.min_points,
        metavar="N",
        help="fewest points of an object (default %(default)s)",
    )
    parser.add_argument(
        "--max-points",
        type=int,
        default=None,
        metavar="N",
        help="most points of an object (default: no limit)",
    )
    parser.add_argument(
        "--min-size",
        type=float,
        default=SEGMENTATION_RULE.min_size,
        metavar="M",
        help="smallest largest extent of an object in metres (default %(default)s)",
    )
    parser.add_argument(
        "--max-size",
        type=float,
        default=SEGMENTATION_RULE.max_size,
        metavar="M",
        help="largest extent of an object in metres (default %(default)s; a table edge is longer)",
    )
    parser.add_argument(
        "--texlet-cell",
        type=float,
        default=0.01,
        metavar="M",
        help="texlet cell edge in metres (default %(default)s; grows on sparse clouds)",
    )


def add_input(parser: argparse.ArgumentParser) -> None:
    """The input of the verbs that look at one frame: a cloud file or a depth image."""
    parser.add_argument(
        "cloud",
        nargs="?",
        help="cloud file: .pcd (ASCII, binary or binary_compressed), .ply, .npy or .npz "
        "(or give --depth)",
    )
    frame = parser.add_argument_group("a depth image instead of a cloud file")
    frame.add_argument(
        "--depth",
        metavar="IMAGE",
        help="16-bit depth image (PNG or TIFF; 0 = no depth), back-projected as PCL's grabbers do",
    )
    frame.add_argument(
        "--rgb", metavar="IMAGE", help="8-bit colour image registered to --depth (same size)"
    )
    frame.add_argument(
        "--intrinsics",
        metavar="FX,FY,CX,CY",
        help="pinhole intrinsics of --depth in pixels (a Kinect v1: 525,525,320,240)",
    )
    frame.add_argument(
        "--depth-scale",
        type=float,
        default=None,
        metavar="M",
        help="metres per depth unit (default 0.001: millimetres)",
    )


def load_input(args):
    """(name for messages, Cloud) of the options add_input defined. The options and the file
    are checked before the readers (numpy, the C++ core) are imported: a refusal is immediate."""
    frame_options = [
        f"--{name.replace('_', '-')}"
        for name in ("rgb", "intrinsics", "depth_scale")
        if getattr(args, name) is not None
    ]
    if args.depth is None:
        if args.cloud is None:
            raise ValueError("give a cloud file or --depth IMAGE --intrinsics FX,FY,CX,CY")
        if frame_options:
            raise ValueError(f"{frame_options[0]} goes with --depth, not with a cloud file")
        cloud_suffix(args.cloud)
        from ..cloud import load_cloud

        return args.cloud, load_cloud(args.cloud)
    if args.cloud is not None:
        raise ValueError("give a cloud file or --depth, not both")
    if args.intrinsics is None:
        raise ValueError("--depth needs --intrinsics FX,FY,CX,CY (the depth camera's, in pixels)")
    try:
        intrinsics = [float(v) for v in args.intrinsics.split(",")]
    except ValueError:
        intrinsics = []
    if len(intrinsics) != 4:
        raise ValueError(f"--intrinsics must be four numbers FX,FY,CX,CY, got '{args.intrinsics}'")
    scale = {} if args.depth_scale is None else {"depth_scale": args.depth_scale}
    from ..cloud import load_rgbd

    return args.depth, load_rgbd(args.depth, args.rgb, intrinsics=intrinsics, **scale)


def pipeline_kwargs(args) -> dict:
    """segment_objects keyword arguments from the options of `add_pipeline`; ValueError for
    bad values (ObjectRule and segment_objects check them)."""
    rule = dataclasses.replace(
        SEGMENTATION_RULE,
        min_points=args.min_points,
        min_size=args.min_size,
        max_size=args.max_size,
    )
    return dict(
        cluster_method=args.method,
        plane_method=args.plane_method,
        voxel_size=args.voxel_size,
        max_planes=args.max_planes,
        supports_only=not args.all_planes,
        min_cluster_size=args.min_points,
        max_cluster_size=args.max_points,
        texlet_cell_size=args.texlet_cell,
        object_rule=rule,
        seed=args.seed,
    )


def add_png(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--png",
        metavar="PATH",
        help="also write a picture of the segments, numbered as in the table, to PATH",
    )


def write_segmentation_png(path, cloud, segmentation) -> None:
    """The camera image (organized clouds with colours) beside the segments, numbered as in
    the printed table."""
    from ..viz.segmentation import plot_segmentation

    labels = segmentation.labels(len(cloud))
    rgb = cloud.colors if cloud.organized and cloud.colors is not None else None
    plot_segmentation(
        path,
        labels,
        shape=cloud.shape if cloud.organized else None,
        points=cloud.flat_points(),
        rgb=rgb,
        numbered=True,
    )
    print(f"wrote {path}")


def object_rows(segmentation, matches=None, names=None):
    header = ["#", "points", "centroid (m)", "extent (m)", "colour", "hue", "eccentricity"]
    if matches is not None:
        header += ["truth", "IoU"]
    rows = []
    for k, obj in enumerate(segmentation.objects):
        p = obj.properties
        row = [
            str(k),
            str(p.n_points),
            " ".join(f"{v:+.3f}" for v in p.centroid),
            " ".join(f"{v:.3f}" for v in p.extent),
            p.colour_name,
            "-" if p.achromatic else f"{p.hue:.0f}",
            f"{p.eccentricity:.2f}",
        ]
        if matches is not None:
            best = max(
                (m for m in matches if m.predicted_id == k), key=lambda m: m.iou, default=None
            )
            row += (
                ["-", "-"]
                if best is None
                else [names.get(best.truth_id, str(best.truth_id)), f"{best.iou:.2f}"]
            )
        rows.append(row)
    return header, rows


def print_table(header, rows, out=None) -> None:
    out = sys.stdout if out is None else out
    widths = [max(len(str(c)) for c in column) for column in zip(header, *rows)]
    for line in [header, ["-" * w for w in widths], *rows]:
        print("  ".join(str(c).rjust(w) for c, w in zip(line, widths)), file=out)


def segmentation_json(segmentation) -> dict:
    return {
        "objects": [
            {
                "indices": obj.indices.tolist(),
                "centroid": obj.centroid.tolist(),
                "extent": obj.extent.tolist(),
                "properties": obj.properties.to_dict(),
                "n_texlets": obj.n_texlets,
                "descriptor": None
                if obj.descriptor is None
                else [float(v) if math.isfinite(v) else None for v in obj.descriptor],
            }
            for obj in segmentation.objects
        ],
        "planes": [
            {"coefficients": p.coefficients.tolist(), "n_inliers": len(p.inliers)}
            for p in segmentation.planes
        ],
        "timings_ms": segmentation.timings_ms,
    }


def write_json(path, payload) -> None:
    with open(path, "w") as stream:
        json.dump(payload, stream, indent=1)
