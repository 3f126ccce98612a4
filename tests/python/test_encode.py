"""hfdraco.encode: the same bytes as hfdraco_encoder for the same options, any sensible input
layout, the report, threads, the log and the GIL."""
import threading
import time

import numpy as np
import pytest

import hfdraco
from conftest import bumpy_sphere, model_path, run, tool
from plyio import read_ply, write_ply

# (Python keyword arguments, the same options as hfdraco_encoder flags)
HEIGHTFIELD_CASES = [
    ({}, ["-method", "heightfield"]),
    ({"bpp": 3.5}, ["-method", "heightfield", "-bpp", "3.5"]),
    ({"bytes": 900}, ["-method", "heightfield", "-bytes", "900"]),
    ({"bpp": 4, "zero_padding": True, "levels": 3, "split_angle": 40, "scale": 0.8},
     ["-method", "heightfield", "-bpp", "4", "-zero_padding", "-levels", "3",
      "-split_angle", "40", "-scale", "0.8"]),
    ({"all_bitplanes": True, "precompensate": 0, "max_patches": 20},
     ["-method", "heightfield", "-all_bitplanes", "-precompensate", "0", "-max_patches", "20"]),
    # Colours (ignored without colours): the weighted split, a pinned share, Draco's coder.
    ({"bpp": 6, "color_weight": 3, "color_codec": "heightfield"},
     ["-method", "heightfield", "-bpp", "6", "-color_weight", "3"]),
    ({"bpp": 8, "color_bpp": 2.5}, ["-method", "heightfield", "-bpp", "8", "-color_bpp", "2.5"]),
    ({"bpp": 12, "color_codec": "draco"},
     ["-method", "heightfield", "-bpp", "12", "-color_codec", "draco"]),
]
STOCK_CASES = [
    ({"method": "kd_tree"}, ["-method", "kd_tree"]),
    ({"method": "kd_tree", "qp": 14, "cl": 10}, ["-method", "kd_tree", "-qp", "14", "-cl", "10"]),
    ({"method": "sequential", "qp": 12, "qn": 10}, ["-method", "sequential", "-qp", "12",
                                                    "-qn", "10"]),
    ({"method": "draco", "cl": 0}, ["-cl", "0"]),
    ({"method": "kd_tree", "qn": -1}, ["-method", "kd_tree", "--skip", "NORMAL"]),
]


def tool_bytes(tmp_path, ply, flags):
    out = tmp_path / "tool.drc"
    run([tool("hfdraco_encoder"), "-i", ply, "-o", out, "-quiet" if "heightfield" in flags else
         "-point_cloud"] + flags)
    return out.read_bytes()


@pytest.mark.parametrize("kwargs,flags", HEIGHTFIELD_CASES + STOCK_CASES)
@pytest.mark.parametrize("attributes", ["positions", "normals+colors"])
def test_bytes_equal_hfdraco_encoder(tmp_path, surface, kwargs, flags, attributes):
    points, normals, colors = surface
    if attributes == "positions":
        normals = colors = None
    ply = tmp_path / "in.ply"
    write_ply(ply, points, normals, colors)
    expected = tool_bytes(tmp_path, ply, flags)
    args = dict(kwargs)
    args.setdefault("method", "heightfield")
    data = hfdraco.encode(points, normals=normals, colors=colors, **args)
    assert isinstance(data, bytes)
    assert data == expected, "%d bytes from Python, %d from hfdraco_encoder %s" % (
        len(data), len(expected), flags)


@pytest.mark.parametrize("method,flags", [("heightfield", ["-method", "heightfield", "-bpp", "2",
                                                            "-quiet"]),
                                           ("kd_tree", ["-method", "kd_tree", "-qp", "11"])])
def test_bunny_bytes_equal_hfdraco_encoder(tmp_path, method, flags):
    # The bunny's points only: bunny.ply also has faces, which the tool may read (the module
    # takes points, normals and colours).
    points = read_ply(model_path("bunny.ply"))["points"]
    ply = tmp_path / "bunny_points.ply"
    write_ply(ply, points)
    expected_path = tmp_path / "bunny.drc"
    run([tool("hfdraco_encoder"), "-i", ply, "-o", expected_path] + flags)
    kwargs = {"bpp": 2.0} if method == "heightfield" else {"qp": 11}
    # float64 input, as numpy users (and Open3D) have it: rounds back to the file's float32.
    data = hfdraco.encode(points.astype(np.float64), method=method, **kwargs)
    assert data == expected_path.read_bytes()


def test_any_real_dtype_and_layout_gives_the_same_bytes(surface):
    points = surface[0]
    reference = hfdraco.encode(points, method="kd_tree", qp=12)
    fortran = np.asfortranarray(points.astype(np.float64))
    strided = np.repeat(points, 2, axis=0)[::2]  # a non-contiguous view
    assert not strided.flags["C_CONTIGUOUS"] and not fortran.flags["C_CONTIGUOUS"]
    for variant in (fortran, strided, points.tolist()):
        assert hfdraco.encode(variant, method="kd_tree", qp=12) == reference
    integers = np.rint(points * 1000).astype(np.int32)
    assert hfdraco.encode(integers, method="kd_tree") == hfdraco.encode(
        integers.astype(np.float32), method="kd_tree")


def test_colors_of_other_types_are_converted(surface):
    points, _, colors = surface
    reference = hfdraco.encode(points, colors=colors, method="kd_tree")
    assert hfdraco.encode(points, colors=colors.astype(np.int64), method="kd_tree") == reference
    assert hfdraco.encode(points, colors=colors / 255.0, method="kd_tree") == reference
    rgba = np.concatenate([colors, np.full((len(colors), 1), 7, np.uint8)], axis=1)
    decoded = hfdraco.decode(hfdraco.encode(points, colors=rgba, method="kd_tree"))
    assert decoded.colors.shape == (len(points), 4)
    # The kd-tree codes 8-bit colours losslessly but reorders the points: compare as multisets.
    def rows(a):
        return a[np.lexsort(a.T[::-1])]
    assert (rows(decoded.colors) == rows(rgba)).all()


def test_encode_report(surface):
    points = surface[0]
    data, report = hfdraco.encode_report(points, bpp=3.0)
    assert report["file_bytes"] == len(data)
    assert report["input_points"] == len(points)
    assert report["bits_per_point"] == pytest.approx(8 * len(data) / len(points))
    assert report["target_met"] == 1.0 and report["bits_per_point"] <= 3.0
    assert report["target_bits_per_point"] == 3.0
    assert report["patches"] >= 1
    assert report["output_points"] == len(hfdraco.decode(data))
    parts = sum(report[k] for k in ("container_bits", "stream_header_bits", "patch_header_bits",
                                    "mask_bits", "wavelet_header_bits", "wavelet_bits"))
    assert parts <= 8 * len(data)
    assert report["method"] == "heightfield" and report["geometry_report"]
    _, psnr_report = hfdraco.encode_report(points, psnr=60)
    assert psnr_report["measured_e_rms_units"] > 0
    data, stock = hfdraco.encode_report(points, method="kd_tree")
    assert stock["file_bytes"] == len(data) and "patches" not in stock


def test_threads_do_not_change_the_bytes(surface):
    points = surface[0]
    assert hfdraco.encode(points, threads=1) == hfdraco.encode(points, threads=2)


def test_log_receives_the_stage_lines(surface):
    lines = []
    hfdraco.encode(surface[0], log=lines.append)
    assert lines and all(isinstance(line, str) and line for line in lines)


def test_gil_is_released_while_encoding():
    points = bumpy_sphere(40000)[0]
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.002)

    thread = threading.Thread(target=ticker)
    thread.start()
    try:
        time.sleep(0.05)
        start = time.monotonic()
        hfdraco.encode(points, bpp=2.0, threads=1)
        end = time.monotonic()
    finally:
        stop.set()
        thread.join()
    during = [t for t in ticks if start <= t <= end]
    assert end - start > 0.2, "the encode was too short to tell"
    # With the GIL held the ticker could not run at all during the call.
    assert len(during) >= 10, "%d ticks in %.2f s of encoding" % (len(during), end - start)


def test_concurrent_calls_from_threads(surface):
    points = surface[0]
    expected = hfdraco.encode(points, bpp=3)
    results, messages = [], []

    def good():
        results.append(hfdraco.encode(points, bpp=3, threads=1))

    def bad():
        for _ in range(20):
            try:
                hfdraco.encode(points, bpp=-1)
            except ValueError as e:
                messages.append(str(e))

    threads = [threading.Thread(target=f) for f in (good, bad, good, bad)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == [expected, expected]
    # Each thread reads its own error message (thread-local in the C API).
    assert len(messages) == 40 and all("option bpp=-1: expects a rate" in m for m in messages)


def test_colors_coded_on_the_grid(surface):
    points, _, colors = surface
    data, report = hfdraco.encode_report(points, colors=colors, bpp=6)
    assert data == hfdraco.encode(points, colors=colors, bpp=6, color_codec="heightfield")
    assert report["colour_coded"] == 1.0
    assert 0 < report["colour_bits"] < 8 * len(data)
    assert 0 <= report["colour_layer_bits"] <= report["colour_bits"]
    assert report["colour_coding_mse"] >= 0 and report["colour_resampling_mse"] >= 0
    assert report["target_met"] == 1.0 and report["bits_per_point"] <= 6
    parts = sum(report[k] for k in ("container_bits", "stream_header_bits", "patch_header_bits",
                                    "mask_bits", "layer_bits", "wavelet_header_bits",
                                    "wavelet_bits", "colour_bits"))
    assert parts == 8 * len(data)
    decoded = hfdraco.decode(data)
    assert decoded.colors is not None and decoded.colors.dtype == np.uint8
    assert decoded.colors.shape == (report["output_points"], 3)
    errors = hfdraco.metrics(points, decoded, original_colors=colors, threads=2)
    # Smooth colours: well above what no colour bits give (~14 dB with color_weight=0), and no
    # better than the exact-colour bound.
    for channel in ("y", "cb", "cr"):
        assert 20 < errors["color_psnr_" + channel] < errors["color_bound_psnr_" + channel] + 1
    assert "color_psnr_y" not in hfdraco.metrics(points, decoded)

    # More colour weight, more colour bits; a pinned share is about what was asked.
    _, heavy = hfdraco.encode_report(points, colors=colors, bpp=6, color_weight=20)
    assert heavy["colour_bits"] > report["colour_bits"]
    _, pinned = hfdraco.encode_report(points, colors=colors, bpp=6, color_bpp=1.5)
    assert 0.75 < pinned["colour_bits"] / (1.5 * len(points)) <= 1.01


def test_colors_carried_by_draco(surface):
    points, _, colors = surface
    data, report = hfdraco.encode_report(points, colors=colors, bpp=12, color_codec="draco")
    assert report["colour_coded"] == 0.0 and report["colour_bits"] == 0.0
    decoded = hfdraco.decode(data)
    assert decoded.colors is not None and decoded.colors.shape == (len(decoded), 3)
    assert hfdraco.metrics(points, decoded, original_colors=colors)["color_psnr_y"] > 20


@pytest.mark.parametrize("kwargs,error,message", [
    ({"color_codec": "jpeg"}, ValueError,
     "option color_codec=jpeg: expects heightfield or draco"),
    ({"color_codec": 1}, TypeError, "color_codec must be a string"),
    ({"color_weight": -1}, ValueError,
     r"option color_weight=-1: expects a weight in \[0, 1000\]"),
    ({"color_weight": 1001}, ValueError, r"expects a weight in \[0, 1000\]"),
    ({"color_weight": "2"}, TypeError, "color_weight must be a number"),
    ({"color_bpp": 0}, ValueError,
     r"option color_bpp=0: expects bits per point in \(0, 1000\]"),
    ({"bpp": 2, "color_bpp": 3}, ValueError, "below the file's bits per point"),
    ({"method": "kd_tree", "color_codec": "draco"}, ValueError,
     "option color_codec only applies to method heightfield"),
    ({"method": "kd_tree", "color_weight": 2}, ValueError, "only applies to method heightfield"),
])
def test_bad_color_options(surface, kwargs, error, message):
    points, _, colors = surface
    with pytest.raises(error, match=message):
        hfdraco.encode(points, colors=colors, **kwargs)
