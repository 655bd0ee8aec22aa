"""Segmentation on real Kinect frames: the mOSD learn split, scored against its labels.

Three pipelines side by side on every frame, default parameters each:

* ``affordpcl``: `perception.segment_objects` (support planes, VCCS + LCCP, the object
  rule), without descriptors;
* ``classic``: PCL's classic tabletop pipeline from our own stages: the two biggest
  RANSAC planes removed (`remove_planes`) and Euclidean clusters of >= 100 points
  (`euclidean_clusters`, 2 cm);
* ``open3d``: Open3D's RANSAC (``segment_plane``, 2 planes) + DBSCAN on a 5 mm voxel
  grid, mapped back to the points (benchmarks/open3d_pipeline.py, its segmentation stages).

Scoring (mOSD's convention, per object part; small, on purpose, and not the library's):
the ``label`` field holds 0 for no depth, 1-9 for the table, 10k+j for part j of object
k-1. A part of >= 200 points is found when a segment has IoU >= 0.5 with it. A false
object is a segment that matches no part with IoU >= 0.5 and whose points are mostly
(> 50 %) table or unlabelled. Times are the median milliseconds of one call per frame
(after one warm-up call), on one core (the process is pinned to its idlest CPU and
Open3D to one thread).

Run: ``PYTHONPATH=python python benchmarks/real_frames.py [--data DIR] [--json PATH]``
(needs ``open3d``, which also reads the ``label`` field).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

#: mOSD learn frames by category (README_mOSD.md).
CATEGORIES = {
    "boxes": range(0, 17),
    "stacked boxes": range(17, 25),
    "occluded": range(25, 33),
    "cylindric": range(33, 45),
}
MIN_PART_POINTS = 200
MIN_IOU = 0.5
FIRST_OBJECT_LABEL = 10

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "real" / "mosd_learn"


def load_frame(path: Path):
    """(points (H, W, 3) float32, colors (H, W, 3) uint8, labels (H * W,) int64) of a mOSD PCD."""
    import open3d as o3d

    cloud = o3d.t.io.read_point_cloud(
        str(path), remove_nan_points=False, remove_infinite_points=False
    )
    points = cloud.point["positions"].numpy().astype(np.float32)
    colors = cloud.point["colors"].numpy().astype(np.uint8)
    labels = cloud.point["label"].numpy().reshape(-1).astype(np.int64)
    shape = (480, 640) if len(points) == 480 * 640 else (1, len(points))
    return points.reshape(*shape, 3), colors.reshape(*shape, 3), labels


def score(truth: np.ndarray, segments: list[np.ndarray]) -> dict:
    """Parts found and false objects of one frame; `segments` are index arrays."""
    predicted = np.full(truth.size, -1, dtype=np.int64)
    for k, members in enumerate(segments):
        predicted[members] = k
    ids, sizes = np.unique(truth[truth >= FIRST_OBJECT_LABEL], return_counts=True)
    parts = ids[sizes >= MIN_PART_POINTS]
    n_segments = len(segments)
    # Intersections of every part with every segment, from one joint histogram.
    part_of = np.full(truth.size, -1, dtype=np.int64)
    for j, part in enumerate(parts):
        part_of[truth == part] = j
    both = (part_of >= 0) & (predicted >= 0)
    joint = np.zeros((len(parts), max(n_segments, 1)), dtype=np.int64)
    np.add.at(joint, (part_of[both], predicted[both]), 1)
    part_sizes = np.bincount(part_of[part_of >= 0], minlength=len(parts))
    segment_sizes = np.array([len(s) for s in segments] or [0])
    union = part_sizes[:, None] + segment_sizes[None, :] - joint
    iou = np.where(union > 0, joint / np.maximum(union, 1), 0.0)
    matched = (iou >= MIN_IOU).any(axis=0)
    false = 0
    for k, members in enumerate(segments):
        background = np.mean(truth[members] < FIRST_OBJECT_LABEL)
        false += bool(not matched[k] and background > 0.5)
    return {
        "parts": len(parts),
        "found": int((iou >= MIN_IOU).any(axis=1).sum()) if n_segments else 0,
        "false_objects": false,
    }


#: Stages of benchmarks/open3d_pipeline.py that segment (the rest describe the objects).
OPEN3D_SEGMENTATION_STAGES = ("finite", "voxel_grid", "planes", "clusters", "map_back")


def pipelines():
    """(name, run(points, colors) -> (list of index arrays, milliseconds or None)); None:
    time the whole call."""
    from affordpcl.perception import euclidean_clusters, remove_planes, segment_objects

    def ours(points, colors):
        return [o.indices for o in segment_objects(points, colors, describe=False).objects], None

    def classic(points, colors):
        removal = remove_planes(points, max_planes=2)
        segments = euclidean_clusters(points, removal.remaining, tolerance=0.02, min_size=100)
        return segments, None

    runs = [("affordpcl", ours), ("classic", classic)]
    try:
        import open3d as o3d

        from open3d_pipeline import segment_objects_open3d
    except ImportError:
        return runs
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)

    def open3d(points, colors):
        result = segment_objects_open3d(points, colors)
        labels = result.labels
        ms = sum(result.timings_ms[stage] for stage in OPEN3D_SEGMENTATION_STAGES)
        return [np.flatnonzero(labels == k) for k in range(labels.max(initial=-1) + 1)], ms

    runs.append(("open3d", open3d))
    return runs


def run(data: Path, log=print) -> dict:
    runs = pipelines()
    results = {name: {} for name, _ in runs}
    for category, frames in CATEGORIES.items():
        for index in frames:
            path = data / f"learn{index}.pcd"
            if not path.exists():
                continue
            points, colors, truth = load_frame(path)
            for name, fn in runs:
                fn(points, colors)  # warm-up: caches, allocator, page faults
                start = time.perf_counter()
                segments, ms = fn(points, colors)
                ms = 1e3 * (time.perf_counter() - start) if ms is None else ms
                entry = score(truth, segments)
                entry.update(ms=ms, category=category)
                results[name][f"learn{index}"] = entry
        log(f"{category}: done")
    return results


def summary(per_frame: dict) -> dict:
    """Per category and in total: parts found (fraction), false objects per frame, median ms."""
    out = {}
    groups = {c: [e for e in per_frame.values() if e["category"] == c] for c in CATEGORIES}
    groups["all"] = list(per_frame.values())
    for group, entries in groups.items():
        if not entries:
            continue
        parts = sum(e["parts"] for e in entries)
        found = sum(e["found"] for e in entries)
        out[group] = {
            "frames": len(entries),
            "parts": parts,
            "found": found,
            "found_fraction": found / parts if parts else float("nan"),
            "false_per_frame": sum(e["false_objects"] for e in entries) / len(entries),
            "median_ms": float(np.median([e["ms"] for e in entries])),
        }
    return out


def print_table(summaries: dict) -> None:
    header = ["pipeline", "category", "frames", "parts found", "false/frame", "median ms"]
    rows = []
    for name, groups in summaries.items():
        for group, s in groups.items():
            rows.append(
                [
                    name,
                    group,
                    str(s["frames"]),
                    f"{s['found']}/{s['parts']} ({100 * s['found_fraction']:.1f}%)",
                    f"{s['false_per_frame']:.2f}",
                    f"{s['median_ms']:.1f}",
                ]
            )
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    for row in [header, ["-" * w for w in widths], *rows]:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths)))
    ours = summaries.get("affordpcl", {}).get("all")
    for name in ("classic", "open3d"):
        other = summaries.get(name, {}).get("all")
        if ours and other:
            ratio = other["median_ms"] / ours["median_ms"]
            print(f"median time {name} / affordpcl: {ratio:.2f}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA, help="mOSD learn directory")
    parser.add_argument("--json", type=Path, help="write per-frame results and summaries here")
    args = parser.parse_args(argv)
    if not args.data.is_dir():
        parser.error(f"no mOSD frames at {args.data}")
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # Open3D's DBSCAN and RANSAC: one core
    if hasattr(os, "sched_setaffinity"):
        from perception import _idlest_cpu

        os.sched_setaffinity(0, {_idlest_cpu(os.sched_getaffinity(0))})
    per_pipeline = run(args.data)
    summaries = {name: summary(frames) for name, frames in per_pipeline.items()}
    print_table(summaries)
    if args.json:
        args.json.write_text(json.dumps({"frames": per_pipeline, "summary": summaries}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
