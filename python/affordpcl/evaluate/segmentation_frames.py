"""The scene pipeline scored on labelled PCD frames: per frame, in total and per category.

`evaluate_segmentation` reads each frame's cloud with `load_cloud` and its
ground truth from an integer PCD field, runs `perception.segment_objects`,
times it and scores it with `score_segmentation`. Frames are grouped into
categories by the number that ends their file name: the ranges given, or by
default the mOSD categories of its learn and test splits (`MOSD_CATEGORIES`,
from the data set's README) for files named learnN.pcd / testN.pcd.
"""

from __future__ import annotations

import os
import re
import time
from dataclasses import asdict, dataclass, is_dataclass

import numpy as np

from .._validation import count
from ._pcd_field import read_pcd_field
from .segmentation import SegmentationScore, check_scoring, score_segmentation, truth_parts


@dataclass(frozen=True)
class Category:
    """Frames whose file name ends in a number from first to last (inclusive)."""

    name: str
    first: int
    last: int


MOSD_CATEGORIES = {
    "learn": (
        Category("boxes", 0, 16),
        Category("stacked boxes", 17, 24),
        Category("occluded", 25, 32),
        Category("cylindric", 33, 44),
    ),
    "test": (
        Category("boxes", 0, 15),
        Category("stacked boxes", 16, 23),
        Category("occluded", 24, 30),
        Category("cylindric", 31, 42),
        Category("mixed", 43, 54),
        Category("complex", 55, 65),
    ),
}

_NUMBERED = re.compile(r"(.*?)(\d+)")


def parse_categories(spec: str) -> tuple[Category, ...]:
    """Categories from "name:first-last,name:first-last,..."."""
    categories = []
    for item in spec.split(","):
        match = re.fullmatch(r"\s*([^:]+?)\s*:\s*(\d+)\s*-\s*(\d+)\s*", item)
        if match is None or int(match[2]) > int(match[3]):
            raise ValueError(f"categories must read 'name:first-last,...', got {item.strip()!r}")
        categories.append(Category(match[1], int(match[2]), int(match[3])))
    return tuple(categories)


def frame_category(path: str, categories=None) -> str | None:
    """The category of a frame's file; None when its name ends in no category's number.

    categories : Categories; None: the mOSD ones of the file name's split (learn, test).
    """
    match = _NUMBERED.fullmatch(os.path.splitext(os.path.basename(path))[0])
    if match is None:
        return None
    if categories is None:
        categories = MOSD_CATEGORIES.get(match[1], ())
    number = int(match[2])
    return next((c.name for c in categories if c.first <= number <= c.last), None)


def labelled_frames(paths) -> list[str]:
    """PCD files of the given file or directory paths (a directory's in the order of
    their numbers, learn2 before learn10)."""

    def natural(name):
        return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]

    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    frames = []
    for path in [os.fspath(p) for p in paths]:
        if os.path.isdir(path):
            names = sorted((n for n in os.listdir(path) if n.lower().endswith(".pcd")), key=natural)
            if not names:
                raise ValueError(f"no .pcd file in '{path}'")
            frames += [os.path.join(path, n) for n in names]
        elif not os.path.exists(path):
            raise FileNotFoundError(f"no such file or directory: '{path}'")
        elif not path.lower().endswith(".pcd"):
            raise ValueError(f"'{path}' is not a .pcd file (truth labels are read from PCD fields)")
        else:
            frames.append(path)
    if not frames:
        raise ValueError("no frames given")
    return frames


@dataclass(frozen=True)
class FrameScore:
    """One frame's score, with its category and the pipeline's time."""

    path: str
    category: str | None
    score: SegmentationScore
    time_ms: float  # segment_objects alone, wall clock
    n_planes: int  # planes segment_objects removed

    def to_dict(self) -> dict:
        return {
            "frame": os.path.basename(self.path),
            "path": self.path,
            "category": self.category,
            "time_ms": self.time_ms,
            "n_planes": self.n_planes,
            **self.score.to_dict(),
        }


def summarize(frames) -> dict:
    """Totals over frames: parts pooled, ARI and times per frame."""
    matches = [m for f in frames for m in f.score.parts]
    found = sum(len(f.score.found) for f in frames)
    aris = [f.score.ari for f in frames if f.score.ari is not None]
    times = [f.time_ms for f in frames]
    false = sum(len(f.score.false_objects) for f in frames)
    return {
        "frames": len(frames),
        "parts": len(matches),
        "found": found,
        "found_fraction": found / len(matches) if matches else None,
        "mean_best_iou": float(np.mean([m.iou for m in matches])) if matches else None,
        "over_segmented": sum(len(f.score.over_segmented) for f in frames),
        "under_segmented": sum(len(f.score.under_segmented) for f in frames),
        "false_objects": false,
        "false_objects_per_frame": false / len(frames) if frames else None,
        "mean_ari": float(np.mean(aris)) if aris else None,
        "median_ms": float(np.median(times)) if times else None,
        "mean_ms": float(np.mean(times)) if times else None,
    }


@dataclass(frozen=True)
class SegmentationEvaluation:
    """Every frame's score; totals and categories summarized from them."""

    frames: list[FrameScore]
    parameters: dict

    @property
    def total(self) -> dict:
        return summarize(self.frames)

    @property
    def categories(self) -> dict:
        names = dict.fromkeys(f.category for f in self.frames if f.category is not None)
        return {n: summarize([f for f in self.frames if f.category == n]) for n in names}

    def to_json(self) -> dict:
        return {
            "frames": [f.to_dict() for f in self.frames],
            "total": self.total,
            "categories": self.categories,
            "parameters": self.parameters,
        }


def evaluate_segmentation(
    paths,
    *,
    truth_field: str = "label",
    convention: str = "mosd",
    min_part_points: int = 200,
    iou: float = 0.5,
    categories=None,
    max_frames: int | None = None,
    plots: str | None = None,
    progress: bool = False,
    **segment_kwargs,
) -> SegmentationEvaluation:
    """Segment and score every labelled PCD frame of `paths` (files or directories).

    truth_field : the integer PCD field with the ground truth, read by `convention`
        (see `score_segmentation`, with min_part_points and iou).
    categories : Categories of frame numbers; None: the mOSD categories by file
        name; () for none.
    max_frames : score only the first frames (in `labelled_frames` order).
    plots : directory for one PNG per frame (image | truth | segments).
    segment_kwargs : passed to `perception.segment_objects`; descriptors are
        not computed (describe=False) unless asked, they do not change segments.
    """
    from tqdm.auto import tqdm

    from ..cloud import load_cloud
    from ..perception import segment_objects

    frames = labelled_frames(paths)
    if max_frames is not None:
        frames = frames[: count("max_frames", max_frames)]
    segment_kwargs = {"describe": False, **segment_kwargs}
    # Checked before any frame is read, so a bad value fails at once, not after a frame.
    check_scoring(convention, min_part_points, iou)
    if plots is not None:
        os.makedirs(plots, exist_ok=True)
    scores = []
    for path in tqdm(frames, desc="frames", unit="frame", disable=not progress):
        cloud = load_cloud(path)
        truth = read_pcd_field(path, truth_field)
        if truth.size != len(cloud):
            raise ValueError(
                f"'{path}': field '{truth_field}' has {truth.size} values for {len(cloud)} points"
            )
        start = time.perf_counter()
        segmentation = segment_objects(cloud, **segment_kwargs)
        time_ms = 1000.0 * (time.perf_counter() - start)
        predicted = segmentation.labels(len(cloud))
        valid = np.isfinite(cloud.flat_points()).all(axis=1)
        score = score_segmentation(
            truth,
            predicted,
            convention=convention,
            min_part_points=min_part_points,
            iou=iou,
            valid=valid,
        )
        category = frame_category(path, categories)
        scores.append(FrameScore(path, category, score, time_ms, len(segmentation.planes)))
        if plots is not None:
            _plot(plots, path, cloud, truth, convention, valid, predicted, score)
    parameters = {
        "truth_field": truth_field,
        "convention": convention,
        "min_part_points": min_part_points,
        "iou": iou,
        "categories": "mosd"
        if categories is None
        else [[c.name, c.first, c.last] for c in categories],
        # JSON-ready: an object rule (a dataclass) as its fields.
        "segment_objects": {
            key: asdict(value) if is_dataclass(value) else value
            for key, value in segment_kwargs.items()
        },
    }
    return SegmentationEvaluation(scores, parameters)


def _plot(directory, path, cloud, truth, convention, valid, predicted, score) -> None:
    from ..viz.segmentation_scores import plot_segmentation_score

    parts, has_truth = truth_parts(truth, convention)
    name = os.path.splitext(os.path.basename(path))[0]
    plot_segmentation_score(
        os.path.join(directory, f"{name}.png"),
        score,
        parts,
        has_truth & valid,
        predicted,
        shape=cloud.shape if cloud.organized else None,
        points=cloud.flat_points(),
        rgb=cloud.colors,
        title=name,
    )
