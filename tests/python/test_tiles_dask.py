"""python3 -m hfdraco.tiles: the tile encodes on a local Dask cluster give the bytes of
hfdraco_tiles (every .glb and tileset.json), also when a worker dies mid-task (Dask reschedules
it); a bad input or a failing tile gives exit status 1 and no tileset.json (docs/tiles.md)."""
import os
import shutil
import subprocess
import sys

import pytest

from conftest import run, tool

pytest.importorskip("dask.distributed",
                    reason="dask.distributed not installed (Debian python3-distributed)")

# A bumpy sphere of 60,000 points with colours, leaves of at most 8,000 points: 9 tiles
# (8 leaves and the root's subsample); -scale 1 for speed.
FLAGS = [("-bpp", "--bpp", "3"), ("-scale", "--scale", "1"),
         ("-tile_points", "--tile-points", "8000"), ("-memory_mb", "--memory-mb", "256")]


def tool_flags():
    return [x for c, _, v in FLAGS for x in (c, v)]


def dask_flags():
    return [x for _, p, v in FLAGS for x in (p, v)]


def files_of(folder):
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in files:
            path = os.path.join(root, name)
            with open(path, "rb") as f:
                out[os.path.relpath(path, folder)] = f.read()
    return out


def run_dask(input_path, out_dir, extra_env=None, workers=2):
    env = dict(os.environ)
    env.update(extra_env or {})
    return subprocess.run([sys.executable, "-m", "hfdraco.tiles", str(input_path), str(out_dir),
                           "--workers", str(workers), "--quiet"] + dask_flags(),
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                          timeout=300)


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tiles_dask")
    cloud = folder / "sphere.ply"
    run([tool("hfdraco_make_surface"), "-o", cloud, "-n", "60000", "-colors"])
    reference = folder / "reference"
    run([tool("hfdraco_tiles"), cloud, reference, "-threads", "2", "-quiet"] + tool_flags())
    files = files_of(reference)
    assert "tileset.json" in files
    assert sum(1 for name in files if name.endswith(".glb")) >= 6
    return folder, cloud, reference, files


def assert_same_tileset(out_dir, reference_files):
    files = files_of(out_dir)
    assert sorted(files) == sorted(reference_files)
    for name, data in reference_files.items():
        assert files[name] == data, "%s differs from hfdraco_tiles' output" % name
    assert not os.path.exists(os.path.join(out_dir, ".work"))


def test_dask_output_is_byte_identical(scene):
    folder, cloud, _, reference_files = scene
    out_dir = folder / "dask"
    result = run_dask(cloud, out_dir)
    assert result.returncode == 0, result.stderr
    assert "9 tiles" in result.stdout
    assert_same_tileset(out_dir, reference_files)


def test_killed_worker_is_retried(scene):
    folder, cloud, _, reference_files = scene
    out_dir = folder / "killed"
    marker = folder / "killed.marker"
    result = run_dask(cloud, out_dir, {"HFDRACO_TILES_TEST_KILL_ONCE": str(marker)})
    assert marker.exists(), "no task killed its worker"
    assert result.returncode == 0, result.stderr
    assert_same_tileset(out_dir, reference_files)


def test_failing_tile_leaves_no_tileset(scene):
    folder, cloud, reference, _ = scene
    out_dir = folder / "failing"
    shutil.copytree(reference, out_dir)  # an earlier run's tileset must not survive
    result = run_dask(cloud, out_dir, {"HFDRACO_TILES_TEST_FAIL_NODE": "2"})
    assert result.returncode == 1
    assert "tile 2" in result.stderr and "failed" in result.stderr
    assert "Traceback" not in result.stderr.split("hfdraco.tiles:")[-1]
    assert sorted(os.listdir(out_dir)) == []


def test_bad_input_fails_cleanly(scene):
    folder, _, _, _ = scene
    bad = folder / "bad.ply"
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 1000\n"
                    b"property float x\nproperty float y\nproperty float z\nend_header\n" +
                    b"\0" * 100)
    for input_path in (bad, folder / "missing.las"):
        out_dir = folder / ("bad_out_" + input_path.stem)
        result = run_dask(input_path, out_dir)
        assert result.returncode == 1, result.stdout
        assert "split failed" in result.stderr and str(input_path.name) in result.stderr
        assert not (out_dir / "tileset.json").exists()
        assert not (out_dir / ".work").exists()
        assert not (out_dir / "tiles").exists()


def test_phases_by_hand(scene):
    """hfdraco_tiles -phase split/encode/write gives the one-process bytes; a write with a node
    not encoded fails, leaving nothing; an encode of a folder not split names the problem."""
    folder, cloud, _, reference_files = scene
    tiles = tool("hfdraco_tiles")
    out_dir = folder / "phases"
    nodes = int(run([tiles, "-phase", "split", cloud, out_dir, "-quiet"] + tool_flags())
                .split("nodes:")[1])
    assert nodes == sum(1 for name in reference_files if name.endswith(".glb"))
    for node in reversed(range(nodes)):  # any order
        run([tiles, "-phase", "encode", out_dir, "-node", node, "-quiet"])
    run([tiles, "-phase", "encode", out_dir, "-node", 0, "-quiet"])  # a repeated job
    run([tiles, "-phase", "write", out_dir])
    assert_same_tileset(out_dir, reference_files)

    partial = folder / "partial"
    run([tiles, "-phase", "split", cloud, partial, "-quiet"] + tool_flags())
    run([tiles, "-phase", "encode", partial, "-node", 0, "-quiet"])
    result = subprocess.run([tiles, "-phase", "write", str(partial)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert result.returncode == 1
    assert "tile 1 has no result" in result.stderr
    assert sorted(os.listdir(partial)) == []

    result = subprocess.run([tiles, "-phase", "encode", str(folder / "never_split"), "-node", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert result.returncode == 1 and "plan" in result.stderr
