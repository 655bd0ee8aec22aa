"""Point clouds in memory and on disk.

`Cloud` holds points (N, 3) or organized (H, W, 3) float32 with NaN for missing
depth, and optional uint8 colours of the same shape. `load_cloud` reads `.pcd`
(ASCII, binary and binary_compressed) and `.ply` through PCL's readers and
`.npy` / `.npz` through numpy (never with pickle); `save_cloud` writes the same
formats. `load_rgbd` back-projects a depth image (and its colour image) as PCL's
grabbers do.
"""

from __future__ import annotations

import numbers
import os
from dataclasses import dataclass

import numpy as np

from ._files import read_npy, read_npz
from ._paths import cloud_suffix, require_regular_file, suffix
from ._validation import as_colors, as_points


@dataclass(frozen=True)
class Cloud:
    """Points with optional colours; organized when points has shape (H, W, 3)."""

    points: np.ndarray
    colors: np.ndarray | None = None

    def __post_init__(self):
        points = as_points(self.points)
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "colors", as_colors(self.colors, points))

    @property
    def organized(self) -> bool:
        return self.points.ndim == 3

    @property
    def shape(self) -> tuple[int, ...]:
        """(H, W) for organized clouds, (N,) otherwise."""
        return self.points.shape[:-1]

    def __len__(self) -> int:
        return int(np.prod(self.shape))

    def flat_points(self) -> np.ndarray:
        """(N, 3) view of the points, row-major for organized clouds."""
        return self.points.reshape(-1, 3)

    def flat_colors(self) -> np.ndarray | None:
        return None if self.colors is None else self.colors.reshape(-1, 3)


def load_cloud(path: str | os.PathLike) -> Cloud:
    """Read a cloud from `.pcd`, `.ply`, `.npy` or `.npz`.

    `.npy` holds the points array; `.npz` holds `points` and optionally `colors`.
    PCD and PLY files are organized when their height is above 1, so a cloud
    saved with shape (1, W, 3) comes back as W unorganized points. Their x, y, z
    may be float or double and their colour a packed `rgb` (float or integer) or
    `rgba` field; other fields (`label`, `intensity`, normals) are skipped.
    Raises FileNotFoundError for a missing file, ValueError for an unknown
    extension, something other than a regular file, or a corrupt, truncated or
    empty file: every header is checked against the data it describes before
    anything is allocated.
    """
    path = os.fspath(path)
    kind = cloud_suffix(path)
    if kind in (".pcd", ".ply"):
        # Imported here: PCL's libraries take 0.1-0.2 s to load, which a refused file and
        # the .npy/.npz formats do not need.
        from . import _core

        read = _core.load_pcd if kind == ".pcd" else _core.load_ply
        points, colors = read(os.fsencode(path))
    elif kind == ".npy":
        points, colors = read_npy(path), None
    else:
        arrays = read_npz(path, required=("points",), optional=("colors",))
        points, colors = arrays["points"], arrays.get("colors")
    try:
        return Cloud(points, colors)
    except (TypeError, ValueError) as error:
        raise ValueError(f"'{os.fsdecode(path)}' holds no valid cloud: {error}") from error


def save_cloud(path: str | os.PathLike, cloud: Cloud, *, binary: bool = True) -> None:
    """Write a cloud as `.pcd` or `.ply` (PCL's writers) or `.npz` (numpy)."""
    if not isinstance(cloud, Cloud):
        raise TypeError(
            f"save_cloud needs a Cloud, got {type(cloud).__name__}"
            " (wrap arrays in Cloud(points, colors))"
        )
    path = os.fspath(path)
    kind = suffix(path)
    if kind in (".pcd", ".ply"):
        from . import _core  # here: see load_cloud

        write = _core.save_pcd if kind == ".pcd" else _core.save_ply
        write(os.fsencode(path), cloud.points, cloud.colors, binary)
    elif kind == ".npz":
        arrays = {"points": cloud.points}
        if cloud.colors is not None:
            arrays["colors"] = cloud.colors
        np.savez(os.fsdecode(path), **arrays)
    else:
        raise ValueError(f"cannot write '{kind}' clouds (use .pcd, .ply or .npz)")


# Images of more pixels than this (8K x 8K) are no depth camera's: refused before decoding.
MAX_IMAGE_PIXELS = 1 << 26


def load_rgbd(
    depth: str | os.PathLike,
    rgb: str | os.PathLike | None = None,
    *,
    intrinsics,
    depth_scale: float = 0.001,
) -> Cloud:
    """The organized cloud of a depth image and its registered colour image.

    `depth` is a 16-bit single-channel PNG or TIFF (as Kinect, RealSense and Azure Kinect tools
    write it: millimetres, 0 where there is no depth), or a 32-bit integer or float image;
    `rgb` an 8-bit colour image of the same size, registered to the depth image, or None.
    `intrinsics` = (fx, fy, cx, cy) in pixels, `depth_scale` the metres per depth unit (0.001
    for millimetres; Open3D's `depth_scale` is its inverse, 1000).

    Pixel (u, v) of depth d becomes z = d * depth_scale, x = (u - cx) z / fx,
    y = (v - cy) z / fy, in float32 as PCL's grabbers compute it: the cloud is the one PCL's
    OpenNI and image grabbers give, NaN where the depth is 0. Raises FileNotFoundError for a
    missing file and ValueError for anything else wrong, naming the file.
    """
    fx, fy, cx, cy = _intrinsics(intrinsics)
    if isinstance(depth_scale, bool) or not isinstance(depth_scale, numbers.Real):
        raise TypeError(f"depth_scale must be a number, got {type(depth_scale).__name__}")
    if not (np.isfinite(depth_scale) and 0 < depth_scale <= 1):
        raise ValueError(
            f"depth_scale must be the metres per depth unit in (0, 1] (0.001 for millimetres), "
            f"got {depth_scale}"
        )
    z = _depth_image(depth) * np.float32(depth_scale)
    height, width = z.shape
    colors = None
    if rgb is not None:
        colors = _colour_image(rgb)
        if colors.shape[:2] != z.shape:
            raise ValueError(
                f"'{os.fsdecode(rgb)}' is {colors.shape[1]} x {colors.shape[0]} pixels and the "
                f"depth image '{os.fsdecode(depth)}' {width} x {height}: the colour image must "
                "be registered to the depth image (same size)"
            )
    z[z == 0] = np.nan
    u = np.arange(width, dtype=np.float32)[None, :]
    v = np.arange(height, dtype=np.float32)[:, None]
    points = np.empty((height, width, 3), np.float32)
    points[..., 0] = (u - np.float32(cx)) * z / np.float32(fx)
    points[..., 1] = (v - np.float32(cy)) * z / np.float32(fy)
    points[..., 2] = z
    return Cloud(points, colors)


def _intrinsics(intrinsics) -> tuple:
    try:
        values = [float(v) for v in intrinsics]
    except (TypeError, ValueError):
        raise TypeError(
            f"intrinsics must be four numbers (fx, fy, cx, cy), got {intrinsics!r}"
        ) from None
    if len(values) != 4 or not np.isfinite(values).all():
        raise ValueError(f"intrinsics must be four finite numbers (fx, fy, cx, cy), got {values}")
    if values[0] <= 0 or values[1] <= 0:
        raise ValueError(f"the focal lengths fx, fy must be positive pixels, got {values[:2]}")
    return tuple(values)


def _open_image(path):
    """A Pillow image of `path` whose header has been read and its size checked."""
    from PIL import Image, UnidentifiedImageError

    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"no such image file: '{os.fsdecode(path)}'")
    require_regular_file(path)
    try:
        image = Image.open(path)
    except (UnidentifiedImageError, Image.DecompressionBombError, OSError, SyntaxError) as error:
        raise ValueError(f"'{os.fsdecode(path)}' is not an image Pillow reads: {error}") from None
    if image.width * image.height > MAX_IMAGE_PIXELS:
        raise ValueError(
            f"'{os.fsdecode(path)}' is {image.width} x {image.height} pixels, more than any "
            f"depth camera's ({MAX_IMAGE_PIXELS} pixels at most)"
        )
    if getattr(image, "n_frames", 1) != 1:
        raise ValueError(f"'{os.fsdecode(path)}' holds {image.n_frames} images, not one")
    return image


def _decode(image, path) -> None:
    try:
        image.load()
    except (OSError, SyntaxError, ValueError) as error:  # truncated or corrupt data
        raise ValueError(f"'{os.fsdecode(path)}' is a damaged image: {error}") from None


def _depth_image(path) -> np.ndarray:
    """float32 depth in the file's units."""
    with _open_image(path) as image:
        if image.mode not in ("I;16", "I;16L", "I;16B", "I", "F"):
            raise ValueError(
                f"'{os.fsdecode(path)}' is a {image.mode} image, not a depth image (16-bit "
                "single channel; were the depth and colour images swapped?)"
            )
        _decode(image, path)
        depth = np.asarray(image).astype(np.float32)
    if not np.isfinite(depth).all() or (depth < 0).any():
        raise ValueError(f"'{os.fsdecode(path)}' holds negative or non-finite depths")
    return depth


def _colour_image(path) -> np.ndarray:
    """uint8 (H, W, 3) RGB."""
    with _open_image(path) as image:
        if image.mode not in ("RGB", "RGBA", "RGBX", "P", "L", "LA", "PA", "CMYK", "YCbCr"):
            raise ValueError(
                f"'{os.fsdecode(path)}' is a {image.mode} image, not an 8-bit colour image "
                "(were the depth and colour images swapped?)"
            )
        _decode(image, path)
        return np.asarray(image.convert("RGB"))
