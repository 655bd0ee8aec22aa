"""`affordpcl evaluate-segmentation DIR|FILES`: the scene pipeline against per-point truth."""

from __future__ import annotations

import os

from ._common import add_common, add_pipeline, pipeline_kwargs, print_table, write_json
from ._learning import check_positive


def add_parser(verbs) -> None:
    from ..choices import TRUTH_CONVENTIONS

    evaluate = verbs.add_parser(
        "evaluate-segmentation",
        help="segmentation scored against labelled PCD frames",
        description="Segment every labelled PCD frame and score the segments against the "
        "per-point ground truth: parts found (a segment with IoU >= --iou), mean best IoU, "
        "over- and under-segmentation, false objects (segments mostly on the table or "
        "background), ARI and time per frame; per frame, in total and per category.",
    )
    evaluate.add_argument("frames", nargs="+", metavar="DIR|FILE", help="PCD files or directories")
    evaluate.add_argument(
        "--truth-field",
        default="label",
        metavar="NAME",
        help="integer PCD field holding the ground truth (default %(default)s)",
    )
    evaluate.add_argument(
        "--truth-convention",
        choices=tuple(TRUTH_CONVENTIONS),
        default="mosd",
        help="what the labels mean; "
        + "; ".join(f"{k}: {v}" for k, v in TRUTH_CONVENTIONS.items())
        + " (default %(default)s)",
    )
    evaluate.add_argument(
        "--min-part-points",
        type=int,
        default=200,
        metavar="N",
        help="smallest part scored (default %(default)s points)",
    )
    evaluate.add_argument(
        "--iou",
        type=float,
        default=0.5,
        help="IoU at which a segment finds a part (default %(default)s)",
    )
    evaluate.add_argument(
        "--categories",
        metavar="SPEC",
        help="frame categories by the number ending the file name, 'name:first-last,...', "
        "or 'none' (default: mOSD's for files named learnN or testN)",
    )
    evaluate.add_argument(
        "--max-frames", type=int, metavar="N", help="score only the first N frames"
    )
    evaluate.add_argument(
        "--plots", metavar="DIR", help="write image | truth | segments per frame as PNG into DIR"
    )
    evaluate.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_common(evaluate)
    add_pipeline(evaluate)
    evaluate.set_defaults(run=run)


def _cell(value, digits=2) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _row(name, summary) -> list[str]:
    return [
        name,
        f"{summary['found']}/{summary['parts']}",
        _cell(None if summary["found_fraction"] is None else 100 * summary["found_fraction"], 1),
        _cell(summary["mean_best_iou"]),
        str(summary["over_segmented"]),
        str(summary["under_segmented"]),
        str(summary["false_objects"]),
        _cell(summary["mean_ari"]),
        _cell(summary["median_ms"], 1),
    ]


def run(args) -> int:
    from ..evaluate.segmentation_frames import evaluate_segmentation, parse_categories, summarize

    check_positive(args, "min_part_points", "max_frames")
    categories = None
    if args.categories is not None:
        categories = () if args.categories == "none" else parse_categories(args.categories)
    result = evaluate_segmentation(
        args.frames,
        truth_field=args.truth_field,
        convention=args.truth_convention,
        min_part_points=args.min_part_points,
        iou=args.iou,
        categories=categories,
        max_frames=args.max_frames,
        plots=args.plots,
        progress=not args.no_progress,
        **pipeline_kwargs(args),
    )
    header = ["frame", "found", "%", "mean IoU", "split", "merged", "false", "ARI", "ms"]
    rows = [_row(os.path.basename(f.path), summarize([f])) for f in result.frames]
    rows += [_row(f"[{name}]", summary) for name, summary in result.categories.items()]
    rows.append(_row("[total]", result.total))
    print_table(header, rows)
    if args.plots:
        print(f"wrote {len(result.frames)} pictures into {args.plots}")
    if args.json:
        write_json(args.json, result.to_json())
    return 0
