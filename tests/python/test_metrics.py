"""hfdraco.metrics: hfdraco_metrics' numbers through the library function."""
import json
import math

import numpy as np
import pytest

import hfdraco
from conftest import run, tool
from plyio import write_ply

KEYS = ["bbox_diagonal", "original_points", "decoded_points", "rms_decoded_to_original",
        "rms_original_to_decoded", "e_rms", "e_units", "psnr", "mls_failures_decoded",
        "mls_failures_original", "d1_mse_decoded_to_original", "d1_mse_original_to_decoded",
        "d1_rms", "d1_psnr", "d2_mse_decoded_to_original", "d2_mse_original_to_decoded",
        "d2_rms", "d2_psnr", "hausdorff", "hausdorff_decoded_to_original",
        "hausdorff_original_to_decoded"]


@pytest.mark.parametrize("with_normals", [False, True])
@pytest.mark.parametrize("raw_points", [False, True])
def test_metrics_equal_hfdraco_metrics(tmp_path, surface, with_normals, raw_points):
    points, normals, _ = surface
    if not with_normals:
        normals = None
    ply = tmp_path / "original.ply"
    write_ply(ply, points, normals)
    data = hfdraco.encode(points, normals=normals, bpp=3)
    drc = tmp_path / "decoded.drc"
    drc.write_bytes(data)
    flags = ["-json", "-threads", "2"] + (["-raw_points"] if raw_points else [])
    expected = json.loads(run([tool("hfdraco_metrics")] + flags + [ply, drc]))
    got = hfdraco.metrics(points, hfdraco.decode(data), original_normals=normals, threads=2,
                          raw_points=raw_points)
    assert sorted(got) == sorted(KEYS)
    for key in KEYS:
        # The tool prints %.17g: the same doubles.
        assert got[key] == expected[key], key
    assert got["e_units"] > 0 and got["psnr"] == pytest.approx(
        20 * math.log10(1e4 / got["e_units"]))


def test_identical_sets_have_no_error(surface):
    points = surface[0]
    got = hfdraco.metrics(points, points.astype(np.float64))
    assert got["d1_rms"] == 0 and got["hausdorff"] == 0
    assert math.isinf(got["d1_psnr"]) and got["d1_psnr"] > 0
    # The MLS terms project onto fitted surfaces: zero up to rounding.
    assert got["e_units"] < 1e-3


def test_more_bits_give_a_smaller_error(surface):
    points = surface[0]
    coarse = hfdraco.metrics(points, hfdraco.decode(hfdraco.encode(points, bpp=1)))
    fine = hfdraco.metrics(points, hfdraco.decode(hfdraco.encode(points, bpp=6)))
    assert fine["e_rms"] < coarse["e_rms"]
