"""`affordpcl demo`: the main job on the built-in tabletop scene."""
from __future__ import annotations

import time

import numpy as np

from ._common import add_common, add_pipeline, object_rows, pipeline_kwargs, print_table, \
    segmentation_json, write_json


def add_parser(verbs) -> None:
    demo = verbs.add_parser("demo", help="the main job on the built-in tabletop scene",
                            description="Render the built-in scene, segment it, report each object "
                                        "against the ground truth and write a PNG.")
    add_common(demo)
    add_pipeline(demo)
    demo.add_argument("--png", default="affordpcl-demo.png", help="figure path (default %(default)s)")
    demo.set_defaults(run=run)


def run(args) -> int:
    from ..evaluate import match_objects, segmentation_ari
    from ..perception import segment_objects
    from ..sim import default_scene
    from ..viz import plot_segmentation

    print(f"rendering the built-in tabletop scene (seed {args.seed}) with a virtual Kinect ...")
    with default_scene(args.seed) as scene:
        frame = scene.render()
        names = dict(scene.objects)
        object_ids = set(scene.object_body_ids)
    truth = np.where(np.isin(frame.labels(), list(object_ids)), frame.labels(), -1)

    start = time.perf_counter()
    segmentation = segment_objects(frame.points, frame.colors, **pipeline_kwargs(args))
    elapsed = 1000 * (time.perf_counter() - start)
    predicted = segmentation.labels(truth.size)
    matches = match_objects(truth, np.where(predicted >= 0, predicted, -1))
    ari = segmentation_ari(truth, np.where(predicted >= 0, predicted, -1))

    print(f"{len(segmentation.planes)} planes removed, {len(segmentation.objects)} objects found "
          f"in {elapsed:.1f} ms ({args.method} clustering)")
    print_table(*object_rows(segmentation, matches, names))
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
        payload = segmentation_json(segmentation)
        payload["truth"] = {"ari": ari, "matches": [
            {"object": names.get(m.truth_id, m.truth_id), "segment": m.predicted_id, "iou": m.iou}
            for m in matches]}
        write_json(args.json, payload)
    return 0
