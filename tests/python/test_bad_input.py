"""Bad input raises a clear exception (never a crash, never a silent result)."""
import numpy as np
import pytest

import hfdraco


@pytest.fixture(scope="module")
def points():
    rng = np.random.default_rng(3)
    return rng.normal(size=(500, 3)).astype(np.float32)


@pytest.mark.parametrize("value,message", [
    (np.zeros((0, 3)), "points is empty"),
    (np.zeros((10, 2)), r"points must have shape \(N, 3\), got \(10, 2\)"),
    (np.zeros((10, 3, 1)), r"points must have shape \(N, 3\), got \(10, 3, 1\)"),
    (np.zeros(30), r"points must have shape \(N, 3\), got \(30,\)"),
    (np.array([[0, 0, 0], [1, np.nan, 2], [3, 4, 5]]), r"points\[1\] = \[1.0, nan, 2.0\] is not finite"),
    (np.array([[0, 0, 0], [1, 2, np.inf]]), r"points\[1\] .* is not finite"),
    (np.array([[0, 0, 0], [1e39, 0, 0]]), r"points\[1\] .* is not finite in float32"),
    ([[0, 0, 0], [1, 2]], "points: not an array"),
])
def test_bad_points_raise_value_error(value, message):
    with pytest.raises(ValueError, match=message):
        hfdraco.encode(value)


@pytest.mark.parametrize("value", [np.zeros((4, 3), dtype=complex), np.array([["a", "b", "c"]]),
                                   np.zeros((4, 3), dtype=bool), np.array([[None, 1, 2]])])
def test_points_of_unusable_types_raise_type_error(value):
    with pytest.raises(TypeError, match="expected real numbers"):
        hfdraco.encode(value)


def test_bad_normals_and_colors(points):
    with pytest.raises(ValueError, match="normals has 499 rows but points has 500"):
        hfdraco.encode(points, normals=points[:-1])
    bad = points.copy()
    bad[7, 2] = np.nan
    with pytest.raises(ValueError, match=r"normals\[7\]"):
        hfdraco.encode(points, normals=bad)
    with pytest.raises(ValueError, match=r"colors must have shape \(N, 3 or 4\)"):
        hfdraco.encode(points, colors=np.zeros((500, 5), np.uint8))
    with pytest.raises(ValueError, match=r"integer colors must be in 0..255 \(got 0 .. 256\)"):
        hfdraco.encode(points, colors=np.full((500, 3), 256) * (np.arange(500) % 2)[:, None])
    with pytest.raises(ValueError, match=r"float colors must be finite and in \[0, 1\]"):
        hfdraco.encode(points, colors=np.full((500, 3), 2.0))


@pytest.mark.parametrize("kwargs,error,message", [
    ({"method": "octree"}, ValueError, "method must be heightfield, kd_tree, sequential or draco"),
    ({"method": 3}, TypeError, "method must be a string"),
    ({"bpp": 2, "bytes": 1000}, ValueError, "give only one of -bpp, -bytes, -psnr"),
    ({"psnr": 70, "all_bitplanes": True}, ValueError, "give only one of"),
    ({"bpp": -1}, ValueError, r"option bpp=-1: expects a rate in \(0, 1000\]"),
    ({"bpp": float("nan")}, ValueError, "option bpp=nan: expects a rate"),
    ({"bytes": 10.5}, ValueError, "option bytes=10.5: expects a positive whole number of bytes"),
    ({"threads": 0}, ValueError, r"option threads=0: expects an integer in 1..1024"),
    ({"levels": 2.5}, ValueError, "option levels=2.5: expects an integer"),
    ({"split_angle": 95}, ValueError, r"expects an angle in \(0, 90\) degrees"),
    ({"bpp": "2"}, TypeError, "bpp must be a number"),
    ({"method": "kd_tree", "bpp": 2}, ValueError, "option bpp only applies to method heightfield"),
    ({"method": "kd_tree", "threads": 2}, ValueError, "option threads only applies"),
    ({"method": "kd_tree", "qp": 31}, ValueError, "quantization bits"),
    ({"method": "kd_tree", "cl": 11}, ValueError, "-cl"),
])
def test_bad_options_raise_with_the_library_message(points, kwargs, error, message):
    with pytest.raises(error, match=message):
        hfdraco.encode(points, **kwargs)


def test_a_failed_call_leaves_the_module_usable(points):
    with pytest.raises(ValueError):
        hfdraco.encode(points, bpp=-1)
    assert len(hfdraco.encode(points, method="kd_tree")) > 0


@pytest.mark.parametrize("data,message", [
    (b"", "empty"),
    (b"garbage, not a Draco file", "not a Draco file"),
    (b"DRACO", "header"),
    (b"DRACO\x02\x02\x00\x00\x00\x00" + bytes(40), ""),
])
def test_bad_bytes_raise_decode_error(data, message):
    with pytest.raises(hfdraco.DecodeError, match=message) as caught:
        hfdraco.decode(data)
    assert isinstance(caught.value, ValueError) and str(caught.value).startswith("hfdraco.decode: ")
    assert len(str(caught.value)) > len("hfdraco.decode: ")


@pytest.mark.parametrize("method", ["heightfield", "kd_tree"])
def test_truncated_and_damaged_files_raise(points, method):
    data = hfdraco.encode(points, method=method)
    for cut in (11, 20, len(data) // 2, len(data) - 1):
        with pytest.raises(hfdraco.DecodeError):
            hfdraco.decode(data[:cut])
    # Flipping bytes must give an exception or a decoded cloud, never a crash.
    rng = np.random.default_rng(5)
    for _ in range(30):
        damaged = bytearray(data)
        for i in rng.integers(11, len(data), 4):
            damaged[i] ^= 0xA5
        try:
            cloud = hfdraco.decode(bytes(damaged))
            assert cloud.points.shape[1] == 3
        except hfdraco.DecodeError:
            pass


@pytest.mark.parametrize("value,error", [("a.drc", TypeError), (12, TypeError),
                                         (None, TypeError)])
def test_decode_refuses_non_bytes(value, error):
    with pytest.raises(error):
        hfdraco.decode(value)


def test_metrics_bad_input(points):
    with pytest.raises(ValueError, match="points is empty"):
        hfdraco.metrics(points, np.zeros((0, 3)))
    with pytest.raises(ValueError, match=r"zero diagonal \(all points coincide\)"):
        hfdraco.metrics(np.zeros((10, 3)), points)
