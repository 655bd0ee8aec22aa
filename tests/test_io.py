"""Round trips through .pcd (ASCII, binary), .ply (ASCII, binary), .npz and .npy; the Cloud type;
PCD files with fields of other tools; depth images (load_rgbd)."""

from __future__ import annotations

import dataclasses
import pathlib

import numpy as np
import pytest

import affordpcl
from affordpcl import Cloud, load_cloud, load_rgbd, save_cloud

FORMATS = [("pcd", True), ("pcd", False), ("ply", True), ("ply", False), ("npz", True)]
FORMAT_IDS = ["pcd-binary", "pcd-ascii", "ply-binary", "ply-ascii", "npz"]


def _exact(ext, binary):
    return binary  # binary formats and npz store the float32 bits; ASCII prints decimals


def _cloud(rng, organized, colored, nan=True):
    shape = (12, 16) if organized else (500,)
    points = rng.uniform(-3, 3, shape + (3,)).astype(np.float32)
    if nan:
        flat = points.reshape(-1, 3)
        flat[::17] = np.nan
    colors = rng.integers(0, 256, shape + (3,), dtype=np.uint8) if colored else None
    return Cloud(points, colors)


def _check_points(loaded, cloud, exact):
    assert loaded.points.dtype == np.float32
    assert loaded.points.shape == cloud.points.shape
    np.testing.assert_array_equal(np.isnan(loaded.points), np.isnan(cloud.points))
    if exact:
        np.testing.assert_array_equal(loaded.points, cloud.points)
    else:
        np.testing.assert_allclose(loaded.points, cloud.points, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("ext, binary", FORMATS, ids=FORMAT_IDS)
@pytest.mark.parametrize("colored", [True, False], ids=["rgb", "xyz"])
def test_round_trip_without_missing_points(tmp_path, rng, ext, binary, colored):
    cloud = _cloud(rng, organized=False, colored=colored, nan=False)
    path = tmp_path / f"cloud.{ext}"
    save_cloud(path, cloud, binary=binary)
    loaded = load_cloud(path)
    _check_points(loaded, cloud, _exact(ext, binary))
    if colored:
        assert loaded.colors is not None and loaded.colors.dtype == np.uint8
        np.testing.assert_array_equal(loaded.colors, cloud.colors)
    else:
        assert loaded.colors is None


@pytest.mark.parametrize("ext, binary", FORMATS, ids=FORMAT_IDS)
def test_round_trip_keeps_missing_points_in_place(tmp_path, rng, ext, binary):
    """NaN points are kept where they were, so indices into the cloud stay valid."""
    cloud = _cloud(rng, organized=False, colored=True)
    path = tmp_path / f"cloud.{ext}"
    save_cloud(path, cloud, binary=binary)
    loaded = load_cloud(path)
    _check_points(loaded, cloud, _exact(ext, binary))
    finite = np.isfinite(cloud.points).all(axis=1)
    np.testing.assert_array_equal(loaded.colors[finite], cloud.colors[finite])


@pytest.mark.parametrize("ext, binary", FORMATS, ids=FORMAT_IDS)
@pytest.mark.parametrize("colored", [True, False], ids=["rgb", "xyz"])
def test_organized_clouds_stay_organized(tmp_path, rng, ext, binary, colored):
    cloud = _cloud(rng, organized=True, colored=colored)
    path = tmp_path / f"frame.{ext}"
    save_cloud(path, cloud, binary=binary)
    loaded = load_cloud(path)
    assert loaded.organized and loaded.shape == (12, 16)
    _check_points(loaded, cloud, _exact(ext, binary))
    if colored:
        assert loaded.colors.shape == (12, 16, 3)
        finite = np.isfinite(cloud.points).all(axis=-1)
        np.testing.assert_array_equal(loaded.colors[finite], cloud.colors[finite])
    else:
        assert loaded.colors is None


@pytest.mark.parametrize(
    "ext, binary",
    [("pcd", True), ("pcd", False), ("npz", True)],
    ids=["pcd-binary", "pcd-ascii", "npz"],
)
def test_colours_of_missing_depth_pixels_are_kept(tmp_path, rng, ext, binary):
    """An RGB-D pixel without depth still has a colour (PCD and npz keep it)."""
    cloud = _cloud(rng, organized=True, colored=True)
    path = tmp_path / f"frame.{ext}"
    save_cloud(path, cloud, binary=binary)
    np.testing.assert_array_equal(load_cloud(path).colors, cloud.colors)


@pytest.mark.parametrize("name", ["row.pcd", "row.ply"])
def test_single_row_organized_cloud_comes_back_unorganized(tmp_path, rng, name):
    """PCD and PLY mark organized clouds by height > 1: a 1 x W cloud is W points, in order."""
    cloud = Cloud(rng.uniform(-1, 1, (1, 7, 3)).astype(np.float32))
    save_cloud(tmp_path / name, cloud)
    loaded = load_cloud(tmp_path / name)
    assert loaded.points.shape == (7, 3)
    np.testing.assert_array_equal(loaded.points, cloud.flat_points())


def test_single_row_organized_cloud_keeps_its_shape_in_npz(tmp_path, rng):
    cloud = Cloud(rng.uniform(-1, 1, (1, 7, 3)).astype(np.float32))
    save_cloud(tmp_path / "row.npz", cloud)
    assert load_cloud(tmp_path / "row.npz").points.shape == (1, 7, 3)


def test_binary_pcd_is_smaller_than_ascii(tmp_path, rng):
    cloud = _cloud(rng, organized=False, colored=True)
    save_cloud(tmp_path / "b.pcd", cloud, binary=True)
    save_cloud(tmp_path / "a.pcd", cloud, binary=False)
    assert (tmp_path / "b.pcd").stat().st_size < (tmp_path / "a.pcd").stat().st_size
    assert (tmp_path / "a.pcd").read_text().splitlines()[10] == "DATA ascii"


def test_paths_as_str_and_pathlib_and_upper_case_suffix(tmp_path, rng):
    cloud = _cloud(rng, organized=False, colored=False, nan=False)
    for path in (str(tmp_path / "a.pcd"), tmp_path / "b.PCD", pathlib.Path(tmp_path) / "c.Ply"):
        save_cloud(path, cloud)
        np.testing.assert_array_equal(load_cloud(path).points, cloud.points)


def test_npy_holds_the_points_array(tmp_path, rng):
    points = rng.uniform(-1, 1, (100, 3)).astype(np.float32)
    np.save(tmp_path / "points.npy", points)
    loaded = load_cloud(tmp_path / "points.npy")
    np.testing.assert_array_equal(loaded.points, points)
    assert loaded.colors is None


def test_npz_written_by_numpy_is_converted(tmp_path, rng):
    """float64 points and int64 colours from another tool become float32 / uint8."""
    points = rng.uniform(-1, 1, (8, 10, 3))
    colors = rng.integers(0, 256, (8, 10, 3))
    np.savez(tmp_path / "frame.npz", points=points, colors=colors)
    loaded = load_cloud(tmp_path / "frame.npz")
    assert loaded.points.dtype == np.float32 and loaded.colors.dtype == np.uint8
    np.testing.assert_allclose(loaded.points, points, rtol=1e-6)
    np.testing.assert_array_equal(loaded.colors, colors)


def test_save_accepts_any_layout_and_dtype_the_cloud_accepts(tmp_path, rng):
    points = np.asfortranarray(rng.uniform(-1, 1, (50, 3)))  # float64, Fortran order
    colors = rng.integers(0, 256, (100, 3)).astype(np.int32)[::2]  # int32, strided
    cloud = Cloud(points, colors)
    for name in ("x.pcd", "x.ply", "x.npz"):
        save_cloud(tmp_path / name, cloud)
        loaded = load_cloud(tmp_path / name)
        np.testing.assert_allclose(loaded.points, points.astype(np.float32))
        np.testing.assert_array_equal(loaded.colors, colors)


def test_a_synthetic_frame_round_trips(tmp_path, scene):
    s = scene("touching", noise=True)
    cloud = Cloud(s.points, s.colors)
    save_cloud(tmp_path / "frame.pcd", cloud)
    loaded = load_cloud(tmp_path / "frame.pcd")
    np.testing.assert_array_equal(loaded.points, s.points)
    np.testing.assert_array_equal(loaded.colors, s.colors)


def test_cloud_properties(rng):
    organized = Cloud(rng.uniform(size=(4, 5, 3)), rng.integers(0, 256, (4, 5, 3), dtype=np.uint8))
    assert organized.organized and organized.shape == (4, 5) and len(organized) == 20
    assert organized.points.dtype == np.float32 and organized.points.flags.c_contiguous
    assert organized.flat_points().shape == (20, 3) and organized.flat_colors().shape == (20, 3)
    np.testing.assert_array_equal(organized.flat_points()[7], organized.points[1, 2])
    flat = Cloud(np.zeros((3, 3)))
    assert (
        not flat.organized and flat.shape == (3,) and len(flat) == 3 and flat.flat_colors() is None
    )
    with pytest.raises(dataclasses.FrozenInstanceError):
        flat.points = np.ones((3, 3))  # frozen


def test_package_exports():
    assert affordpcl.load_cloud is load_cloud and affordpcl.save_cloud is save_cloud
    assert affordpcl.Cloud is Cloud


# --- PCD files with other fields than ours --------------------------------------------------------


def _binary_pcd(path, fields, sizes, types, records):
    """A binary PCD of `records` (a structured array) with the given header."""
    n = len(records)
    header = (
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
        f"FIELDS {' '.join(fields)}\nSIZE {' '.join(map(str, sizes))}\n"
        f"TYPE {' '.join(types)}\nCOUNT {' '.join('1' * len(fields))}\n"
        f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary\n"
    )
    path.write_bytes(header.encode() + records.tobytes())


def _packed(colors):
    return (colors[:, 0].astype("<u4") << 16) | (colors[:, 1].astype("<u4") << 8) | colors[:, 2]


def test_pcd_with_double_xyz_label_float_packed_rgb_and_intensity(tmp_path, rng):
    points = rng.uniform(-2, 2, (50, 3))
    colors = rng.integers(0, 256, (50, 3), dtype=np.uint8)
    records = np.zeros(
        50, [("x", "<f8"), ("y", "<f8"), ("z", "<f8"), ("label", "<u4"), ("rgb", "<f4"),
             ("intensity", "<f4")]
    )  # fmt: skip
    records["x"], records["y"], records["z"] = points.T
    records["label"] = np.arange(50)
    records["rgb"] = _packed(colors).view("<f4")  # PCL's float-packed rgb: the same 32 bits
    records["intensity"] = 7.5
    _binary_pcd(tmp_path / "extra.pcd", records.dtype.names, (8, 8, 8, 4, 4, 4), "FFFUFF", records)
    loaded = load_cloud(tmp_path / "extra.pcd")
    np.testing.assert_array_equal(loaded.points, points.astype(np.float32))
    np.testing.assert_array_equal(loaded.colors, colors)


def test_pcd_with_rgba_before_xyz(tmp_path, rng):
    """mOSD's layout: FIELDS label x y z rgba, TYPE U F F F U (alpha in the top byte)."""
    points = rng.uniform(-2, 2, (40, 3)).astype(np.float32)
    colors = rng.integers(0, 256, (40, 3), dtype=np.uint8)
    records = np.zeros(40, [("label", "<u4"), ("x", "<f4"), ("y", "<f4"), ("z", "<f4"),
                            ("rgba", "<u4")])  # fmt: skip
    records["x"], records["y"], records["z"] = points.T
    records["rgba"] = _packed(colors) | np.uint32(0xFF000000)
    _binary_pcd(tmp_path / "mosd.pcd", records.dtype.names, (4,) * 5, "UFFFU", records)
    loaded = load_cloud(tmp_path / "mosd.pcd")
    np.testing.assert_array_equal(loaded.points, points)
    np.testing.assert_array_equal(loaded.colors, colors)


def test_pcd_whose_colour_field_is_not_packed_is_refused(tmp_path):
    records = np.zeros(3, [("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "u1")])
    _binary_pcd(tmp_path / "rgb8.pcd", records.dtype.names, (4, 4, 4, 1), "FFFU", records)
    with pytest.raises(ValueError, match="rgb8.pcd.*packed 32-bit"):
        load_cloud(tmp_path / "rgb8.pcd")


# --- depth images -------------------------------------------------------------------------------

INTRINSICS = (500.0, 520.0, 3.5, 2.0)  # fx != fy and an off-centre principal point


def _depth_frame(rng):
    depth = rng.integers(400, 5000, (6, 9)).astype(np.uint16)
    depth[1, 2] = depth[4, 7] = 0  # no depth
    colors = rng.integers(0, 256, (6, 9, 3), dtype=np.uint8)
    return depth, colors


def _back_projected(depth, scale=0.001):
    fx, fy, cx, cy = INTRINSICS
    v, u = np.mgrid[0 : depth.shape[0], 0 : depth.shape[1]]
    z = np.where(depth == 0, np.nan, depth * scale)
    return np.dstack([(u - cx) * z / fx, (v - cy) * z / fy, z])


@pytest.mark.parametrize("suffix", [".png", ".tiff"])
def test_load_rgbd_back_projects_16_bit_depth(tmp_path, rng, suffix):
    from PIL import Image

    depth, colors = _depth_frame(rng)
    Image.fromarray(depth).save(tmp_path / f"depth{suffix}")
    Image.fromarray(colors).save(tmp_path / f"rgb{suffix}")
    cloud = load_rgbd(tmp_path / f"depth{suffix}", tmp_path / f"rgb{suffix}", intrinsics=INTRINSICS)
    assert cloud.organized and cloud.shape == (6, 9)
    np.testing.assert_allclose(cloud.points, _back_projected(depth), rtol=1e-6, atol=1e-7)
    np.testing.assert_array_equal(cloud.colors, colors)
    assert np.isnan(cloud.points[1, 2]).all() and np.isnan(cloud.points[4, 7]).all()
    # Pixel (u, v) = (8, 0): right of the principal point and above it.
    assert cloud.points[0, 8, 0] > 0 and cloud.points[0, 8, 1] < 0


def test_load_rgbd_without_colour_and_another_depth_unit(tmp_path, rng):
    from PIL import Image

    depth, _ = _depth_frame(rng)
    Image.fromarray(depth).save(tmp_path / "depth.png")
    cloud = load_rgbd(tmp_path / "depth.png", intrinsics=INTRINSICS, depth_scale=0.0001)
    assert cloud.colors is None
    np.testing.assert_allclose(cloud.points, _back_projected(depth, 0.0001), rtol=1e-6)


def test_load_rgbd_refuses_what_is_no_registered_frame(tmp_path, rng):
    from PIL import Image

    depth, colors = _depth_frame(rng)
    Image.fromarray(depth).save(tmp_path / "depth.png")
    Image.fromarray(colors).save(tmp_path / "rgb.png")
    Image.fromarray(colors[:5]).save(tmp_path / "small.png")
    (tmp_path / "text.png").write_text("not an image")
    depth_png, rgb_png = tmp_path / "depth.png", tmp_path / "rgb.png"
    cases = [
        ((rgb_png, depth_png), {}, "rgb.png.*not a depth image.*swapped"),
        ((depth_png, depth_png), {}, "not an 8-bit colour image.*swapped"),
        ((depth_png, tmp_path / "small.png"), {}, "registered"),
        ((tmp_path / "text.png",), {}, "text.png.*not an image"),
        ((depth_png,), {"depth_scale": 1000}, "metres per depth unit"),
        ((depth_png,), {"depth_scale": 0.0}, "metres per depth unit"),
    ]
    for args, options, message in cases:
        with pytest.raises(ValueError, match=message):
            load_rgbd(*args, intrinsics=INTRINSICS, **options)
    for intrinsics in [(500, 500, 3), (0, 500, 3, 2), (500, 500, np.nan, 2)]:
        with pytest.raises(ValueError, match="intrinsics|focal"):
            load_rgbd(depth_png, intrinsics=intrinsics)
    with pytest.raises(FileNotFoundError, match="missing.png"):
        load_rgbd(tmp_path / "missing.png", intrinsics=INTRINSICS)
