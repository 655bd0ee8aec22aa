"""Files written by others: PCL's and the mOSD's PCDs, and Kinect depth + RGB TIFF images.

Every other file test reads what affordpcl wrote, so a bug made twice (R and B swapped, x and y
swapped in both writer and reader) would pass there. Here the expected values come from
elsewhere: a PCD decoder written out below (binary_compressed: LZF, field by field) that
shares nothing with PCL, the TIFF images read by Pillow directly, and the depth images'
back-projection, which must give the PCD's points to 1e-6 m.

The data is `../shared/data/real/` beside the checkout (see its README); the tests skip
without it, and the package never reads it.
"""

from __future__ import annotations

import re
import struct
from pathlib import Path

import numpy as np
import pytest

from affordpcl import load_cloud, load_rgbd
from affordpcl.cli import main

REAL = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "real"
GRABBER = REAL / "pcl_test" / "grabber_sequences"
FRAMES = ["frame_20121214T142255.814212", "frame_20121214T142256.068683",
          "frame_20121214T142256.332395"]  # fmt: skip


@pytest.fixture(scope="module")
def real():
    if not REAL.is_dir():
        pytest.skip(f"the real data is not beside this checkout ({REAL})")
    return REAL


# --- an independent PCD reader ------------------------------------------------------------------


def _lzf_decompress(data: bytes, size: int) -> bytes:
    """LZF as liblzf defines it: a control byte < 32 starts a literal run of ctrl + 1 bytes;
    otherwise its top 3 bits (7: plus the next byte) + 2 are a length and its low 5 bits with
    the next byte an offset back into the output."""
    out = bytearray()
    i = 0
    while i < len(data):
        ctrl = data[i]
        i += 1
        if ctrl < 32:
            out += data[i : i + ctrl + 1]
            i += ctrl + 1
            continue
        length = ctrl >> 5
        if length == 7:
            length += data[i]
            i += 1
        start = len(out) - ((ctrl & 31) << 8) - data[i] - 1
        i += 1
        length += 2
        chunk = out[start : start + length]
        if len(chunk) < length:  # a copy longer than its distance repeats what it copies
            chunk = (chunk * (length // len(chunk) + 1))[:length]
        out += chunk
    assert len(out) == size
    return bytes(out)


TYPES = {("F", 4): "<f4", ("F", 8): "<f8", ("U", 4): "<u4", ("I", 4): "<i4", ("U", 1): "u1"}


def _read_pcd(path: Path) -> tuple[dict, dict]:
    """(header, {field: array}) of a binary or binary_compressed PCD with COUNT 1 fields."""
    raw = path.read_bytes()
    header, offset = {}, 0
    while True:
        end = raw.index(b"\n", offset)
        words = raw[offset:end].decode().split()
        offset = end + 1
        if words and not words[0].startswith("#"):
            header[words[0]] = words[1:]
        if words and words[0] == "DATA":
            break
    n = int(header["WIDTH"][0]) * int(header["HEIGHT"][0])
    dtypes = [np.dtype(TYPES[t, int(s)]) for t, s in zip(header["TYPE"], header["SIZE"])]
    if header["DATA"][0] == "binary_compressed":
        compressed, size = struct.unpack_from("<II", raw, offset)
        data = _lzf_decompress(raw[offset + 8 : offset + 8 + compressed], size)
        fields, at = {}, 0  # field-major: every x, then every y, ...
        for name, dtype in zip(header["FIELDS"], dtypes):
            fields[name] = np.frombuffer(data, dtype, n, at)
            at += n * dtype.itemsize
    else:
        record = np.dtype(list(zip(header["FIELDS"], dtypes)))
        table = np.frombuffer(raw, record, n, offset)
        fields = {name: table[name] for name in header["FIELDS"]}
    return header, fields


def _expected(path: Path):
    """(points (N, 3) float32, colours (N, 3) uint8, header) by the independent reader."""
    header, fields = _read_pcd(path)
    points = np.stack([fields["x"], fields["y"], fields["z"]], axis=1).astype(np.float32)
    packed = fields.get("rgba", fields.get("rgb"))
    packed = np.asarray(packed).view("<u4")  # a float-packed rgb is the same 32 bits
    colours = np.stack([(packed >> 16) & 255, (packed >> 8) & 255, packed & 255], axis=1)
    return points, colours.astype(np.uint8), header


def _check_against_the_independent_reader(path: Path):
    points, colours, header = _expected(path)
    cloud = load_cloud(path)
    width, height = int(header["WIDTH"][0]), int(header["HEIGHT"][0])
    assert cloud.shape == ((height, width) if height > 1 else (width,))
    np.testing.assert_array_equal(cloud.flat_points(), points)  # NaN where NaN
    finite = np.isfinite(points).all(axis=1)
    np.testing.assert_array_equal(cloud.flat_colors()[finite], colours[finite])
    return cloud


# --- PCL's test clouds and the mOSD --------------------------------------------------------------

# name: (finite points, {(row, column): (colour, point)}) of organized 640 x 480 frames, read
# once with the reader above.
KNOWN = {
    "mosd_learn/learn0.pcd": (  # FIELDS label x y z rgba, TYPE U F F F U
        182_292,
        {
            (181, 36): ((213, 190, 157), (-0.6420599818229675, -0.13248859345912933, 1.189)),
            (315, 351): ((110, 64, 39), (0.04715999960899353, 0.11303430050611496, 0.786)),
            (471, 78): ((234, 209, 179), (-0.293940007686615, 0.2817685902118683, 0.6390001)),
        },
    ),
    "pcl_test/office1.pcd": (  # FIELDS x y z rgb, TYPE F F F F: rgb is a float's 32 bits
        254_456,
        {
            (18, 332): ((143, 133, 195), (0.07282286137342453, -1.3472230434417725, 3.186)),
            (233, 254): ((186, 143, 113), (-0.634857177734375, -0.06733334064483643, 5.05)),
            (466, 594): ((138, 180, 200), (1.1450589895248413, 0.9444646835327148, 2.194)),
        },
    ),
    "pcl_test/table_scene_mug_stereo_textured.pcd": (
        209_280,
        {
            (10, 194): ((16, 15, 251), (-0.26197999715805054, -0.4443199932575226, 2.0082)),
            (262, 520): ((240, 241, 19), (0.19029000401496887, 0.036726001650094986, 0.91668)),
        },
    ),
    "pcl_test/milk_cartoon_all_small_clorox.pcd": (
        241_407,
        {
            (17, 530): ((94, 83, 39), (0.8223534226417542, -0.8692334294319153, 2.051)),
            (201, 133): ((4, 12, 60), (-0.22095809876918793, -0.04561334103345871, 0.622)),
        },
    ),
}


@pytest.mark.parametrize("name", list(KNOWN))
def test_organized_frames_written_by_pcl(real, name):
    cloud = load_cloud(real / name)
    assert cloud.organized and cloud.shape == (480, 640) and cloud.colors is not None
    finite, pixels = KNOWN[name]
    assert int(np.isfinite(cloud.points).all(axis=-1).sum()) == finite
    for (row, column), (colour, point) in pixels.items():
        assert tuple(cloud.colors[row, column]) == colour
        np.testing.assert_allclose(cloud.points[row, column], point, rtol=1e-6)


def test_every_mosd_frame_loads(real):
    frames = sorted((real / "mosd_learn").glob("learn*.pcd"))
    assert len(frames) == 45
    for path in frames:
        cloud = load_cloud(path)
        assert cloud.shape == (480, 640) and cloud.colors is not None
        assert np.isfinite(cloud.points).all(axis=-1).sum() > 50_000, path.name


def test_unorganized_milk_carton_with_its_nans_dropped(real):
    cloud = _check_against_the_independent_reader(real / "pcl_test" / "milk_color.pcd")
    assert not cloud.organized and len(cloud) == 13_704
    assert np.isfinite(cloud.points).all()


@pytest.mark.slow  # the pure-Python LZF takes seconds per frame
@pytest.mark.parametrize(
    "name",
    [*KNOWN, *(f"pcl_test/grabber_sequences/pcd/{frame}.pcd" for frame in FRAMES)],
)
def test_every_point_and_colour_as_the_independent_reader_reads_them(real, name):
    _check_against_the_independent_reader(real / name)


# --- depth images: the same frame as PCD and as TIFF ---------------------------------------------


def _intrinsics(xml: Path):
    """(fx, fy, cx, cy), metres per depth unit of the <depth> element of PCL's image grabber
    intrinsics file."""
    depth = re.search(r"<depth>(.*)</depth>", xml.read_text(), re.S).group(1)

    def value(tag):
        return float(re.search(rf"<{tag}>([^<]*)</{tag}>", depth).group(1))

    names = ("focal_length_x", "focal_length_y", "principal_point_x", "principal_point_y")
    return tuple(value(n) for n in names), value("z_multiplication_factor")


@pytest.mark.parametrize("frame", FRAMES)
def test_depth_images_back_project_to_the_grabbers_pcd(real, frame):
    intrinsics, scale = _intrinsics(GRABBER / "tiff" / f"{frame}.xml")
    assert intrinsics == (525.0, 525.0, 320.0, 240.0) and scale == 0.001
    tiff = GRABBER / "tiff" / frame
    cloud = load_rgbd(
        f"{tiff}_depth.tiff", f"{tiff}_rgb.tiff", intrinsics=intrinsics, depth_scale=scale
    )
    pcd = load_cloud(GRABBER / "pcd" / f"{frame}.pcd")
    assert cloud.shape == pcd.shape == (480, 640)
    missing = np.isnan(pcd.points)
    np.testing.assert_array_equal(np.isnan(cloud.points), missing)
    assert (~missing).all(axis=-1).sum() > 200_000
    np.testing.assert_allclose(cloud.points[~missing], pcd.points[~missing], rtol=0, atol=1e-6)
    # x grows along a row and y down the columns, both through zero at the principal point.
    v, u = np.nonzero(~missing.any(axis=-1))
    assert (np.sign(cloud.points[v, u, 0]) == np.sign(u - 320.0)).all()
    assert (np.sign(cloud.points[v, u, 1]) == np.sign(v - 240.0)).all()
    # The PCD's colours are the RGB image's, channel by channel, at every pixel with depth.
    np.testing.assert_array_equal(
        cloud.colors[~missing.any(axis=-1)], pcd.colors[~missing.any(axis=-1)]
    )


def test_pixel_colours_of_the_pcd_are_the_rgb_images(real):
    """A few pixels of distinct red, green and blue read by Pillow from the TIFF: a PCD reader
    that swaps R and B fails here."""
    from PIL import Image

    frame = FRAMES[0]
    image = np.asarray(Image.open(GRABBER / "tiff" / f"{frame}_rgb.tiff"))
    pcd = load_cloud(GRABBER / "pcd" / f"{frame}.pcd")
    finite = np.isfinite(pcd.points).all(axis=-1)
    spread = image.astype(int).max(axis=-1) - image.astype(int).min(axis=-1)
    v, u = np.nonzero(
        finite & (spread > 60) & (np.abs(image[..., 0].astype(int) - image[..., 2]) > 40)
    )
    assert len(v) > 100
    for k in np.linspace(0, len(v) - 1, 7).astype(int):
        np.testing.assert_array_equal(pcd.colors[v[k], u[k]], image[v[k], u[k]])


def test_segment_a_depth_image_from_the_command_line(real, capsys):
    tiff = GRABBER / "tiff" / FRAMES[0]
    code = main(
        [
            "segment",
            "--depth",
            f"{tiff}_depth.tiff",
            "--rgb",
            f"{tiff}_rgb.tiff",
            "--intrinsics",
            "525,525,320,240",
        ]
    )
    assert code == 0
    assert f"{tiff}_depth.tiff: 307200 points" in capsys.readouterr().out
