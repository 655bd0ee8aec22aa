"""`affordpcl predict MODEL CLOUD`: the affordances of every object in a cloud."""

from __future__ import annotations

from ._affordances import affordance_text, prediction_json
from ._common import (
    add_common,
    add_input,
    add_pipeline,
    add_png,
    load_input,
    pipeline_kwargs,
    print_table,
    write_json,
    write_segmentation_png,
)
from ._learning import add_jobs


def add_parser(verbs) -> None:
    predict = verbs.add_parser(
        "predict",
        help="affordances of every object in a cloud file",
        description="Segment the cloud into objects and predict each object's affordances with "
        "the model's confidences.",
    )
    predict.add_argument(
        "model",
        help="model file written by `affordpcl train` ('builtin': the cached built-in model)",
    )
    add_input(predict)
    predict.add_argument(
        "--threshold",
        type=float,
        default=0.0,
        metavar="T",
        help="list the affordances with confidence > T (default 0: every "
        "affordance the model infers)",
    )
    add_common(predict)
    add_pipeline(predict)
    add_png(predict)
    add_jobs(predict)  # used when 'builtin' must be trained first
    predict.set_defaults(run=run)


def run(args) -> int:
    if not 0 <= args.threshold < 1:
        raise ValueError(f"--threshold must be in [0, 1), got {args.threshold}")
    # The cloud first: before the model, which may take minutes to train, and before the
    # imports, so that a refused file is told at once.
    name, cloud = load_input(args)
    from ..affordance_model import load_affordance_model
    from ..perception import segment_objects

    model = load_affordance_model(args.model, n_jobs=args.jobs, progress=not args.no_progress)
    # No descriptors here: the model computes its own kind from each object's points.
    segmentation = segment_objects(cloud, describe=False, **pipeline_kwargs(args))
    predictions = model.predict_objects(segmentation)
    print(f"{name}: {len(segmentation.objects)} objects")
    rows = [
        [str(k), " ".join(f"{v:+.3f}" for v in o.centroid), affordance_text(s, args.threshold)]
        for k, (o, s) in enumerate(zip(segmentation.objects, predictions.confidences))
    ]
    print_table(["#", "centroid (m)", "affordances (confidence)"], rows)
    if args.json:
        write_json(
            args.json,
            {
                "model": args.model,
                "threshold": args.threshold,
                "objects": prediction_json(segmentation, predictions, args.threshold),
            },
        )
    if args.png:
        write_segmentation_png(args.png, cloud, segmentation)
    return 0
