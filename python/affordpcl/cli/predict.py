"""`affordpcl predict MODEL CLOUD`: the affordances of every object in a cloud."""
from __future__ import annotations

import numpy as np

from ._common import add_common, add_pipeline, pipeline_kwargs, print_table, write_json
from ._learning import add_jobs


def add_parser(verbs) -> None:
    predict = verbs.add_parser(
        "predict", help="affordances of every object in a cloud file",
        description="Segment the cloud into objects and predict each object's affordances with "
                    "the model's confidences.")
    predict.add_argument("model", help="model file written by `affordpcl train` ('builtin': the "
                                       "cached built-in model)")
    predict.add_argument("cloud", help="cloud file: .pcd, .ply, .npy or .npz")
    predict.add_argument("--threshold", type=float, default=0.0, metavar="T",
                         help="list the affordances with confidence > T (default 0: every "
                              "affordance the model infers)")
    add_common(predict)
    add_pipeline(predict)
    add_jobs(predict)     # used when 'builtin' must be trained first
    predict.set_defaults(run=run)


def load_any_model(spec, *, n_jobs: int = 1, progress: bool = True):
    """(model, extra) of a model file, or of the built-in model for 'builtin'."""
    from ..learn import load_model
    from ..models import BUILTIN, builtin_model

    return builtin_model(n_jobs=n_jobs, progress=progress) if spec == BUILTIN \
        else load_model(spec)


def _descriptor(obj, kind: str):
    """The object's descriptor of the model's kind, or None when it has none."""
    from ..perception import describe_as

    try:
        return describe_as(obj.points, kind)
    except ValueError:       # too few points or texlets, or all on a line
        return None


def object_predictions(model, segmentation, descriptor: str) -> tuple[list, list]:
    """(confidences, presence scores): (T,) per segmented object each, None for an object
    without a descriptor. The confidences are paper 1's (0 = not inferred); the presence
    scores (`predict_scores`) rank the objects for any one affordance, e.g. a replacement.

    descriptor : a name of `perception.DESCRIPTOR_KINDS`, the one the model was
        trained on (its metadata says). It is computed from each object's points
        as the training views' were.
    """
    from ..perception import DESCRIPTOR_KINDS

    if descriptor not in DESCRIPTOR_KINDS:
        raise ValueError(f"unknown descriptor {descriptor!r} in the model's metadata")
    rows = [_descriptor(o, descriptor) for o in segmentation.objects]
    described = [k for k, row in enumerate(rows) if row is not None]
    confidences, presence = [None] * len(rows), [None] * len(rows)
    if described:
        X = np.array([rows[k] for k in described], dtype=np.float64)
        for k, c, p in zip(described, model.predict_confidence(X), model.predict_scores(X)):
            confidences[k], presence[k] = c, p
    return confidences, presence


def affordance_text(scores, threshold: float) -> str:
    from ..corpus import AFFORDANCES

    if scores is None:
        return "(no descriptor: too few points or surface patches)"
    listed = sorted(((s, a) for a, s in zip(AFFORDANCES, scores) if s > threshold), reverse=True)
    return ", ".join(f"{a} {s:.2f}" for s, a in listed) or "(none)"


def prediction_json(segmentation, scores, presence, threshold: float = 0.0) -> list:
    """Per object: where it is, its confidences and presence scores, and the affordances whose
    confidence is above `threshold`."""
    from ..corpus import AFFORDANCES

    def named(values):
        return None if values is None else dict(zip(AFFORDANCES, map(float, values)))

    return [{"index": k, "centroid": o.centroid.tolist(), "extent": o.extent.tolist(),
             "n_points": int(len(o.indices)), "confidence": named(s), "presence": named(p),
             "affordances": [] if s is None else [a for a, v in zip(AFFORDANCES, s)
                                                  if v > threshold]}
            for k, (o, s, p) in enumerate(zip(segmentation.objects, scores, presence))]


def run(args) -> int:
    from .. import load_cloud
    from ..perception import segment_objects

    if not 0 <= args.threshold < 1:
        raise ValueError(f"--threshold must be in [0, 1), got {args.threshold}")
    model, extra = load_any_model(args.model, n_jobs=args.jobs, progress=not args.no_progress)
    cloud = load_cloud(args.cloud)
    # No descriptors here: object_predictions computes the model's own kind from the points.
    segmentation = segment_objects(cloud, describe=False, **pipeline_kwargs(args))
    # Models saved before the descriptor was recorded were all trained on "relations".
    scores, presence = object_predictions(model, segmentation, extra.get("descriptor", "relations"))
    print(f"{args.cloud}: {len(segmentation.objects)} objects")
    rows = [[str(k), " ".join(f"{v:+.3f}" for v in o.centroid), affordance_text(s, args.threshold)]
            for k, (o, s) in enumerate(zip(segmentation.objects, scores))]
    print_table(["#", "centroid (m)", "affordances (confidence)"], rows)
    if args.json:
        write_json(args.json, {"model": args.model, "threshold": args.threshold,
                               "objects": prediction_json(segmentation, scores, presence,
                                                          args.threshold)})
    return 0
