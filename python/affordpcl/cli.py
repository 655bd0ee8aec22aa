"""The `affordpcl` command line.

Each verb has --help, --seed and --json PATH. Errors in the user's input
(a missing or corrupt file, an absurd parameter) end the command with exit code
2 and one line on stderr naming what was wrong.
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from . import __version__

_METHODS = ("supervoxel", "euclidean", "organized")
_PLANE_METHODS = ("ransac", "organized", "none")


def _add_common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=0, help="seed of every random step (default 0)")
    parser.add_argument("--json", metavar="PATH", help="also write the results as JSON to PATH")


def _add_pipeline(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--method", choices=_METHODS, default="supervoxel",
                        help="object clustering (default supervoxel: VCCS + LCCP)")
    parser.add_argument("--plane-method", choices=_PLANE_METHODS, default="ransac",
                        help="plane removal (default ransac)")
    parser.add_argument("--voxel-size", type=float, default=0.0, metavar="M",
                        help="voxel grid edge in metres before segmentation (default 0: none)")


def _pipeline_kwargs(args) -> dict:
    return dict(cluster_method=args.method, plane_method=args.plane_method,
                voxel_size=args.voxel_size, seed=args.seed)


def _colour_name(props) -> str:
    if props.achromatic:
        grey = float(np.mean(props.dominant_rgb)) / 255.0
        return "white" if grey > 0.8 else "black" if grey < 0.2 else "grey"
    names = ((15, "red"), (45, "orange"), (70, "yellow"), (160, "green"), (200, "cyan"),
             (260, "blue"), (320, "purple"), (360, "red"))
    return next(name for limit, name in names if props.hue < limit)


def _object_rows(segmentation, matches=None, names=None):
    header = ["#", "points", "centroid (m)", "extent (m)", "colour", "hue", "eccentricity"]
    if matches is not None:
        header += ["truth", "IoU"]
    rows = []
    for k, obj in enumerate(segmentation.objects):
        p = obj.properties
        row = [str(k), str(p.n_points), " ".join(f"{v:+.3f}" for v in p.centroid),
               " ".join(f"{v:.3f}" for v in p.extent), _colour_name(p),
               "-" if p.achromatic else f"{p.hue:.0f}", f"{p.eccentricity:.2f}"]
        if matches is not None:
            best = max((m for m in matches if m.predicted_id == k), key=lambda m: m.iou, default=None)
            row += ["-", "-"] if best is None else [names.get(best.truth_id, str(best.truth_id)),
                                                    f"{best.iou:.2f}"]
        rows.append(row)
    return header, rows


def _print_table(header, rows, out=sys.stdout) -> None:
    widths = [max(len(str(c)) for c in column) for column in zip(header, *rows)]
    for line in [header, ["-" * w for w in widths], *rows]:
        print("  ".join(str(c).rjust(w) for c, w in zip(line, widths)), file=out)


def _segmentation_json(segmentation) -> dict:
    return {
        "objects": [
            {"indices": obj.indices.tolist(), "centroid": obj.centroid.tolist(),
             "extent": obj.extent.tolist(), "properties": obj.properties.to_dict(),
             "n_texlets": obj.n_texlets,
             "descriptor": None if obj.descriptor is None else
             [None if not np.isfinite(v) else float(v) for v in obj.descriptor]}
            for obj in segmentation.objects
        ],
        "planes": [{"coefficients": p.coefficients.tolist(), "n_inliers": int(len(p.inliers))}
                   for p in segmentation.planes],
        "timings_ms": segmentation.timings_ms,
    }


def _write_json(path, payload) -> None:
    with open(path, "w") as stream:
        json.dump(payload, stream, indent=1)


def run_segment(args) -> int:
    from . import load_cloud
    from .perception import segment_objects

    cloud = load_cloud(args.cloud)
    segmentation = segment_objects(cloud, **_pipeline_kwargs(args))
    print(f"{args.cloud}: {len(cloud)} points, {len(segmentation.planes)} planes removed, "
          f"{len(segmentation.objects)} objects")
    _print_table(*_object_rows(segmentation))
    print("timings (ms): " + ", ".join(f"{k} {v:.1f}" for k, v in segmentation.timings_ms.items()))
    if args.json:
        _write_json(args.json, _segmentation_json(segmentation))
    return 0


def run_demo(args) -> int:
    from .evaluate import match_objects, segmentation_ari
    from .perception import segment_objects
    from .sim import default_scene
    from .viz import plot_segmentation

    print(f"rendering the built-in tabletop scene (seed {args.seed}) with a virtual Kinect ...")
    with default_scene(args.seed) as scene:
        frame = scene.render()
        names = dict(scene.objects)
        object_ids = set(scene.object_body_ids)
    truth = np.where(np.isin(frame.labels(), list(object_ids)), frame.labels(), -1)

    start = time.perf_counter()
    segmentation = segment_objects(frame.points, frame.colors, **_pipeline_kwargs(args))
    elapsed = 1000 * (time.perf_counter() - start)
    predicted = segmentation.labels(truth.size)
    matches = match_objects(truth, np.where(predicted >= 0, predicted, -1))
    ari = segmentation_ari(truth, np.where(predicted >= 0, predicted, -1))

    print(f"{len(segmentation.planes)} planes removed, {len(segmentation.objects)} objects found "
          f"in {elapsed:.1f} ms ({args.method} clustering)")
    _print_table(*_object_rows(segmentation, matches, names))
    found = sum(m.iou >= 0.5 for m in matches)
    print(f"ground truth: {found}/{len(matches)} objects found with IoU >= 0.5; "
          f"adjusted Rand index {ari:.3f}")
    for m in matches:
        if m.iou < 0.5:
            print(f"  missed: {names.get(m.truth_id, m.truth_id)} (best IoU {m.iou:.2f})")
    plot_segmentation(args.png, predicted, shape=frame.points.shape[:2], rgb=frame.colors,
                      truth=np.where(truth >= 0, truth, -2))
    print(f"wrote {args.png}")
    if args.json:
        payload = _segmentation_json(segmentation)
        payload["truth"] = {"ari": ari, "matches": [
            {"object": names.get(m.truth_id, m.truth_id), "segment": m.predicted_id, "iou": m.iou}
            for m in matches]}
        _write_json(args.json, payload)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="affordpcl", description="What is an unknown object for? Affordances from RGB-D clouds.")
    parser.add_argument("--version", action="version", version=f"affordpcl {__version__}")
    verbs = parser.add_subparsers(dest="verb", required=True, metavar="VERB")

    demo = verbs.add_parser("demo", help="the main job on the built-in tabletop scene",
                            description="Render the built-in scene, segment it, report each object "
                                        "against the ground truth and write a PNG.")
    _add_common(demo)
    _add_pipeline(demo)
    demo.add_argument("--png", default="affordpcl-demo.png", help="figure path (default %(default)s)")
    demo.set_defaults(run=run_demo)

    segment = verbs.add_parser("segment", help="objects in a cloud file (.pcd, .ply, .npy, .npz)",
                               description="Remove the big planes of a cloud, cluster the rest into "
                                           "objects and describe each one.")
    segment.add_argument("cloud", help="cloud file: .pcd (ASCII or binary), .ply, .npy or .npz")
    _add_common(segment)
    _add_pipeline(segment)
    segment.set_defaults(run=run_segment)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (ValueError, TypeError, OSError) as error:
        print(f"affordpcl {args.verb}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
