#!/usr/bin/python3
"""Reads a PLY point cloud with Open3D, compresses it with hfdraco, decodes it and prints the
geometry error (hfdraco_metrics' numbers, through the library).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/compress_ply.py bunny.ply --bpp 2

Needs Debian's python3-open3d and python3-numpy (run it with /usr/bin/python3).
"""
import argparse
import time

import numpy as np
import open3d as o3d

import hfdraco


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("input", help="a .ply (or any format Open3D reads) point cloud")
    parser.add_argument("-o", "--output", help="also write the .drc file here")
    parser.add_argument("--method", default="heightfield",
                        help="heightfield (default), kd_tree or sequential")
    parser.add_argument("--bpp", type=float, help="height field: bits per point (default 2)")
    parser.add_argument("--psnr", type=float, help="height field: quality target in dB")
    parser.add_argument("--qp", type=int, default=11, help="kd_tree / sequential: position bits")
    args = parser.parse_args()

    cloud = o3d.io.read_point_cloud(args.input)
    points = np.asarray(cloud.points)  # (N, 3) float64
    if len(points) == 0:
        parser.error("%s: no points read" % args.input)
    normals = np.asarray(cloud.normals) if cloud.has_normals() else None
    colors = np.asarray(cloud.colors) if cloud.has_colors() else None  # floats in [0, 1]

    start = time.perf_counter()
    kwargs = {"qp": args.qp}
    if args.method == "heightfield":
        kwargs.update(bpp=args.bpp, psnr=args.psnr)
    data = hfdraco.encode(points, normals=normals, colors=colors, method=args.method, **kwargs)
    encode_seconds = time.perf_counter() - start
    if args.output:
        with open(args.output, "wb") as f:
            f.write(data)

    start = time.perf_counter()
    decoded = hfdraco.decode(data)
    decode_seconds = time.perf_counter() - start
    errors = hfdraco.metrics(points, decoded, original_normals=normals)

    print("input:   %s: %d points%s%s" % (args.input, len(points),
                                          ", normals" if normals is not None else "",
                                          ", colours" if colors is not None else ""))
    print("encoded: %d bytes, %.4f bits per point (%s), %.2f s" %
          (len(data), 8.0 * len(data) / len(points), args.method, encode_seconds))
    print("decoded: %d points, %.3f s" % (len(decoded), decode_seconds))
    print("E_rms:   %.4f units of 1e-4 d_B (PSNR %.2f dB)" % (errors["e_units"], errors["psnr"]))
    print("MPEG:    D1 PSNR %.2f dB, D2 PSNR %.2f dB; Hausdorff %.6g (d_B %.6g)" %
          (errors["d1_psnr"], errors["d2_psnr"], errors["hausdorff"], errors["bbox_diagonal"]))


if __name__ == "__main__":
    main()
