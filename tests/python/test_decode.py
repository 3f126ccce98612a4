"""hfdraco.decode: equals hfdraco_decoder's output for height-field and stock files; files made by
stock draco_encoder (point clouds and meshes) decode."""
import shutil

import numpy as np
import pytest

import hfdraco
from conftest import model_path, run, tool
from plyio import read_ply, write_ply

CUBE_OBJ = """v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
"""


def decoder_output(tmp_path, drc):
    ply = tmp_path / "decoded.ply"
    run([tool("hfdraco_decoder"), "-i", drc, "-o", ply])
    return read_ply(ply)


def assert_same_as_decoder(tmp_path, data, expect_method):
    drc = tmp_path / "x.drc"
    drc.write_bytes(data)
    expected = decoder_output(tmp_path, drc)
    decoded = hfdraco.decode(data)
    assert decoded.method == expect_method
    assert decoded.points.dtype == np.float32 and decoded.points.shape == expected["points"].shape
    assert np.array_equal(decoded.points, expected["points"])
    for name in ("normals", "colors", "faces"):
        got = getattr(decoded, name)
        if name in expected:
            assert got is not None, name
            assert np.array_equal(got, expected[name]), name
        else:
            assert got is None, name
    return decoded


@pytest.mark.parametrize("method,kwargs", [("heightfield", {"bpp": 3}),
                                           ("kd_tree", {"qp": 12}),
                                           ("sequential", {"qp": 10})])
@pytest.mark.parametrize("attributes", ["positions", "normals+colors"])
def test_decode_equals_hfdraco_decoder(tmp_path, surface, method, kwargs, attributes):
    points, normals, colors = surface
    if attributes == "positions":
        normals = colors = None
    data = hfdraco.encode(points, normals=normals, colors=colors, method=method, **kwargs)
    decoded = assert_same_as_decoder(tmp_path, data, method)
    if method != "heightfield":
        assert len(decoded) == len(points)
    assert decoded.normals is None if normals is None else decoded.normals.dtype == np.float32
    assert decoded.colors is None if colors is None else decoded.colors.dtype == np.uint8


def test_kd_tree_round_trip_is_within_quantization(surface):
    points = surface[0]
    decoded = hfdraco.decode(hfdraco.encode(points, method="kd_tree", qp=16))
    # The same points in another order, each moved by at most half a quantization step
    # (extent / (2^16 - 1)) per coordinate.
    assert len(decoded) == len(points)
    step = np.ptp(points, axis=0).max() / (2 ** 16 - 1)
    distances = np.linalg.norm(decoded.points[:, None, :] - points[None, :, :], axis=2)
    assert distances.min(axis=1).max() <= 0.5 * step * 3 ** 0.5 * 1.01
    assert distances.min(axis=0).max() <= 0.5 * step * 3 ** 0.5 * 1.01


def test_heightfield_decode_is_near_the_input(surface):
    points = surface[0]
    decoded = hfdraco.decode(hfdraco.encode(points, bpp=8))
    # Every decoded point lies near the bumpy sphere (radius 0.95 .. 1.05).
    radius = np.linalg.norm(decoded.points, axis=1)
    assert len(decoded) > len(points) // 2
    assert radius.min() > 0.9 and radius.max() < 1.1


@pytest.fixture
def draco_encoder():
    path = shutil.which("draco_encoder") or "/usr/bin/draco_encoder"
    if not shutil.os.access(path, shutil.os.X_OK):
        pytest.skip("stock draco_encoder (Debian package draco) not installed")
    return path


def test_stock_draco_point_cloud_decodes(tmp_path, surface, draco_encoder):
    points, normals, colors = surface
    ply = tmp_path / "in.ply"
    write_ply(ply, points, normals, colors)
    drc = tmp_path / "stock.drc"
    run([draco_encoder, "-point_cloud", "-i", ply, "-o", drc, "-qp", "14"])
    decoded = assert_same_as_decoder(tmp_path, drc.read_bytes(), "kd_tree")
    assert len(decoded) == len(points) and decoded.faces is None


def test_stock_draco_mesh_decodes_with_faces(tmp_path, draco_encoder):
    obj = tmp_path / "cube.obj"
    obj.write_text(CUBE_OBJ)
    drc = tmp_path / "cube.drc"
    run([draco_encoder, "-i", obj, "-o", drc, "-qp", "10"])
    decoded = assert_same_as_decoder(tmp_path, drc.read_bytes(), "edgebreaker")
    assert decoded.faces.shape == (12, 3) and decoded.faces.dtype == np.uint32
    assert len(decoded) == 8
    # The cube's corners come back exactly (0 and 1 are on the quantization grid).
    corners = {tuple(p) for p in decoded.points.tolist()}
    assert corners == {(x, y, z) for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)}


def test_bunny_heightfield_file_decodes_like_the_tool(tmp_path):
    path = model_path("bunny.ply")
    drc = tmp_path / "bunny.drc"
    run([tool("hfdraco_encoder"), "-i", path, "-point_cloud", "-o", drc, "-method",
         "heightfield", "-bpp", "2", "-quiet"])
    decoded = assert_same_as_decoder(tmp_path, drc.read_bytes(), "heightfield")
    assert 30000 < len(decoded) < 42000


def test_decode_accepts_bytes_like_inputs(surface):
    data = hfdraco.encode(surface[0], method="kd_tree")
    reference = hfdraco.decode(data).points
    for variant in (bytearray(data), memoryview(data), np.frombuffer(data, dtype=np.uint8)):
        assert np.array_equal(hfdraco.decode(variant).points, reference)
