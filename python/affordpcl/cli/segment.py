"""`affordpcl segment CLOUD`: the objects of a user's cloud file."""

from __future__ import annotations

from ._common import (
    add_common,
    add_input,
    add_pipeline,
    load_input,
    object_rows,
    pipeline_kwargs,
    print_table,
    segmentation_json,
    write_json,
)


def add_parser(verbs) -> None:
    segment = verbs.add_parser(
        "segment",
        help="objects in a cloud file (.pcd, .ply, .npy, .npz) or a depth image",
        description="Remove the big planes of a cloud, cluster the rest into "
        "objects and describe each one.",
    )
    add_input(segment)
    add_common(segment)
    add_pipeline(segment)
    segment.set_defaults(run=run)


def run(args) -> int:
    from ..perception import segment_objects

    name, cloud = load_input(args)
    segmentation = segment_objects(cloud, **pipeline_kwargs(args))
    print(
        f"{name}: {len(cloud)} points, {len(segmentation.planes)} planes removed, "
        f"{len(segmentation.objects)} objects"
    )
    print_table(*object_rows(segmentation))
    print("timings (ms): " + ", ".join(f"{k} {v:.1f}" for k, v in segmentation.timings_ms.items()))
    if args.json:
        write_json(args.json, segmentation_json(segmentation))
    return 0
