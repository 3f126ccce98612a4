"""examples/python/compress_ply.py runs (needs Debian's python3-open3d; skipped without it) and
prints the numbers hfdraco.metrics gives for the same input."""
import importlib.util
import os
import re
import subprocess
import sys

import pytest

import hfdraco
from conftest import bumpy_sphere
from plyio import write_ply

SCRIPT = os.path.join(os.environ.get("HFDRACO_SOURCE_DIR", os.path.join(
    os.path.dirname(__file__), "..", "..")), "examples", "python", "compress_ply.py")


@pytest.mark.skipif(importlib.util.find_spec("open3d") is None,
                    reason="open3d not installed (Debian package python3-open3d)")
@pytest.mark.parametrize("flags", [["--bpp", "3"], ["--method", "kd_tree", "--qp", "12"]])
def test_compress_ply_example(tmp_path, flags):
    points, normals, colors = bumpy_sphere(3000)
    ply = tmp_path / "sphere.ply"
    write_ply(ply, points, normals, colors)
    drc = tmp_path / "sphere.drc"
    result = subprocess.run([sys.executable, SCRIPT, str(ply), "-o", str(drc)] + flags,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ))
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "3000 points, normals, colours" in out, out
    size = int(re.search(r"encoded: (\d+) bytes", out).group(1))
    assert size == drc.stat().st_size
    decoded = hfdraco.decode(drc.read_bytes())
    assert "decoded: %d points" % len(decoded) in out
    expected = hfdraco.metrics(points, decoded, original_normals=normals)
    assert "E_rms:   %.4f units" % expected["e_units"] in out, out
