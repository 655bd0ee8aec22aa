"""Test views as `predict` sees objects: in kitchen scenes of several objects, through the
default scene pipeline.

For each view of a test object a kitchen scene is drawn from the test corpus
(`robot.kitchen.kitchen_layout`: the object required, `n_objects - 1` others
standing apart, stable poses, all in the image), rendered with Kinect noise and
segmented by `perception.segment_objects` with its defaults, as `predict` and
`replace` run it (support planes, supervoxel clustering, the plausibility rule).
Ground truth only says which segment is scored for the object: the one with the
highest IoU with its pixels, whatever that IoU. A segment that is a fragment
of the object, or the object merged with a neighbour, is scored as it is, as a
robot would act on it. A view in which no accepted segment touches the object
has no descriptor (the object was lost: `corpus_views` counts it as skipped, and
an object lost in every view as unseen, scored as nothing predicted).

Design decisions (docs/algorithms.md, "Kitchen test views"): only the test
object is scored in its scenes, so that every object has the same number of
views; the scene's other objects come from the test corpus (metric-scale
objects only, as every kitchen scene), drawn by the view's seed.
"""

from __future__ import annotations

import numpy as np

__all__ = ["KITCHEN_OBJECTS", "KITCHEN_VIEW_VERSION", "kitchen_views"]

#: Objects per kitchen scene, the test object included (as in the replacement evaluation).
KITCHEN_OBJECTS = 5
#: Version of what makes a kitchen view (layout, scene, pipeline choice): in the cache key.
KITCHEN_VIEW_VERSION = 2
#: Objects lie as they come to rest, however far that is from their mesh's upright (a spoon
#: modelled standing lies on the table); and up to this long (the table region is 0.52 m
#: deep): a test set is what a kitchen holds, not what the replacement scenes' limits keep.
_MAX_TILT_DEG, _MAX_EXTENT = 180.0, 0.42


#: Layout seeds tried for one view before it counts as not placed (a crowded draw can fail).
_ATTEMPTS = 3


def kitchen_views(corpus, object_id: str, seeds, *, n_objects: int = KITCHEN_OBJECTS) -> tuple:
    """(clouds, IoUs, placed): for each seed, the points of the segment scored for `object_id`
    in a kitchen scene of that seed (of `n_objects`, or of every metric-scale object of a
    smaller corpus) ((0, 3) when none touches it), in the sensor's optical
    frame, and that segment's IoU with the object (0 when lost); `placed` is how many of the
    scenes could hold the object at all (a pan longer than the table region holds none)."""
    # A small test corpus makes smaller scenes: every metric-scale object it has.
    n_objects = min(n_objects, sum(1 for obj in corpus if obj.metric_scale))
    clouds, ious, placed = [], [], 0
    for seed in seeds:
        frame, body = _scene(corpus, object_id, int(seed), n_objects)
        if frame is None:
            clouds.append(np.zeros((0, 3), np.float32))
            ious.append(0.0)
            continue
        placed += 1
        cloud, iou = _scored_segment(frame, body)
        clouds.append(cloud)
        ious.append(iou)
    return clouds, ious, placed


def _scene(corpus, object_id, seed, n_objects):
    """(frame, the object's body) of a kitchen scene holding the object, or (None, None)."""
    from ..robot.kitchen import KitchenScene, kitchen_layout

    for attempt in np.random.SeedSequence([seed]).generate_state(_ATTEMPTS):
        try:
            layout = kitchen_layout(
                corpus,
                n_objects=n_objects,
                seed=int(attempt) % 2**31,
                require=(object_id,),
                max_tilt_deg=_MAX_TILT_DEG,
                max_extent=_MAX_EXTENT,
            )
        except RuntimeError:  # the object or enough others did not fit this draw
            continue
        with KitchenScene(layout) as scene:
            frame = scene.render(rng=np.random.default_rng(seed))
            body = next(b for b, p in scene.kitchen.items() if p.object_id == object_id)
        return frame, body
    return None, None


def _scored_segment(frame, body) -> tuple:
    """The points of the default pipeline's segment with the highest IoU with `body`'s
    pixels, and that IoU; ((0, 3), 0.0) when no accepted segment touches it."""
    from ..perception import segment_objects
    from .segmentation import match_objects

    points = frame.points.reshape(-1, 3)
    truth = np.where(frame.labels().reshape(-1) == body, 0, -1)
    segmentation = segment_objects(frame.points, frame.colors, describe=False)
    match = match_objects(truth, segmentation.labels(len(points)))
    if not match or match[0].predicted_id < 0:
        return np.zeros((0, 3), np.float32), 0.0
    chosen = segmentation.objects[match[0].predicted_id]
    return np.asarray(points[chosen.indices], dtype=np.float32), match[0].iou
