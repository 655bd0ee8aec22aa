"""segment_objects on real Kinect frames (../shared/data/real beside the checkout; skipped
without it): support planes only, no table as an object, descriptors on sparse clouds.

The mOSD frames carry per-point labels (0 no depth, 1-9 table, 10k+j object parts);
Open3D reads that field, so the labelled tests need it too.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from affordpcl import load_cloud
from affordpcl.perception import segment_objects

REAL = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "real"


def _real(*parts) -> Path:
    path = REAL.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"the real data is not beside this checkout ({path})")
    return path


def _mosd(index: int):
    """(points (480, 640, 3), colors, labels (H * W,)) of mOSD learn frame `index`."""
    o3d = pytest.importorskip("open3d")
    cloud = o3d.t.io.read_point_cloud(
        str(_real("mosd_learn", f"learn{index}.pcd")),
        remove_nan_points=False,
        remove_infinite_points=False,
    )
    points = cloud.point["positions"].numpy().reshape(480, 640, 3).astype(np.float32)
    colors = cloud.point["colors"].numpy().reshape(480, 640, 3).astype(np.uint8)
    return points, colors, cloud.point["label"].numpy().reshape(-1).astype(np.int64)


def _parts_found_and_false(labels, segmentation):
    """(parts of >= 200 points found with IoU >= 0.5, all such parts, segments mostly table)."""
    ids, sizes = np.unique(labels[labels >= 10], return_counts=True)
    found = 0
    for part in ids[sizes >= 200]:
        mask = labels == part
        best = max(
            (np.sum(mask[o.indices]) / (mask.sum() + len(o.indices) - np.sum(mask[o.indices])))
            for o in segmentation.objects
        )
        found += best >= 0.5
    table = sum(np.mean(labels[o.indices] < 10) > 0.5 for o in segmentation.objects)
    return found, int(np.sum(sizes >= 200)), table


def test_an_object_alone_keeps_its_faces():
    """milk_color.pcd is a milk carton without its table: its biggest face holds nothing up."""
    cloud = load_cloud(_real("pcl_test", "milk_color.pcd"))
    segmentation = segment_objects(cloud, describe=False)
    assert segmentation.planes == []
    assert len(segmentation.objects) == 1
    assert len(segmentation.objects[0].indices) >= 0.95 * len(cloud)


# One frame per mOSD category: a box front, box tops, a stacked pair, cylinders; the
# second RANSAC plane of each is an object's face, which used to be removed. (Some
# cylindric frames label a pot's handles or a bowl's inside as parts of their own,
# which the colour re-join of the clustering merges: benchmarks/real_frames.py counts them.)
@pytest.mark.parametrize("index", [0, 20, 28, 35])
def test_mosd_frames_keep_object_faces_and_drop_table_pieces(index):
    points, colors, labels = _mosd(index)
    segmentation = segment_objects(points, colors, describe=False)
    assert len(segmentation.planes) == 1  # the table; the frames are cropped to it
    found, parts, table = _parts_found_and_false(labels, segmentation)
    assert found >= parts - 1, f"{found} of {parts} parts found"
    assert table == 0, "a piece of the table was returned as an object"
    for _, reason in segmentation.rejected:
        assert reason  # each refused cluster says why


def test_a_downsampled_frame_is_still_described():
    """On a cloud already downsampled to 1 cm the texlet cell grows with the spacing."""
    points, _, _ = _mosd(0)
    flat = points.reshape(-1, 3)
    flat = flat[np.isfinite(flat).all(axis=1)]
    _, first = np.unique(np.floor(flat / 0.01).astype(np.int64), axis=0, return_index=True)
    sparse = flat[np.sort(first)]  # one point per 1 cm voxel
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        segmentation = segment_objects(sparse)
    assert len(segmentation.objects) >= 2
    for obj in segmentation.objects:
        assert obj.n_texlets >= 2
        assert obj.texlet_cell_size > 0.01
    with pytest.warns(UserWarning, match=r"segment 0 \(\d+ points\) cannot be described"):
        segment_objects(sparse, adapt_texlet_cell=False)
