"""`affordpcl segment CLOUD`: the objects of a user's cloud file."""

from __future__ import annotations

from ._common import (
    add_common,
    add_input,
    add_pipeline,
    add_png,
    load_input,
    object_rows,
    pipeline_kwargs,
    print_table,
    segmentation_json,
    write_json,
    write_segmentation_png,
)


def add_parser(verbs) -> None:
    segment = verbs.add_parser(
        "segment",
        help="objects in a cloud file (.pcd, .ply, .npy, .npz) or a depth image",
        description="Remove the planes that hold the scene up (table, floor, walls), "
        "cluster the rest into objects, keep the plausible ones and describe each one.",
    )
    add_input(segment)
    add_common(segment)
    add_pipeline(segment)
    add_png(segment)
    segment.set_defaults(run=run)


def run(args) -> int:
    name, cloud = load_input(args)  # first: a refused file need not wait for the C++ core
    from ..perception import segment_objects

    segmentation = segment_objects(cloud, **pipeline_kwargs(args))
    print(
        f"{name}: {len(cloud)} points, {len(segmentation.planes)} planes removed, "
        f"{len(segmentation.objects)} objects"
    )
    print_table(*object_rows(segmentation))
    for obj, reason in segmentation.rejected:
        print(f"not an object: {len(obj.indices)} points, {reason}")
    print("timings (ms): " + ", ".join(f"{k} {v:.1f}" for k, v in segmentation.timings_ms.items()))
    if args.json:
        write_json(args.json, segmentation_json(segmentation))
    if args.png:
        write_segmentation_png(args.png, cloud, segmentation)
    return 0
