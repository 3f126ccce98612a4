"""Minimal binary little-endian PLY reading and writing for the Python tests (numpy only): the
vertex properties Draco reads (x y z, nx ny nz, red green blue alpha) and triangle faces."""
import numpy as np

_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "<i2",
          "int16": "<i2", "ushort": "<u2", "uint16": "<u2", "int": "<i4", "int32": "<i4",
          "uint": "<u4", "uint32": "<u4", "float": "<f4", "float32": "<f4", "double": "<f8",
          "float64": "<f8"}


def write_ply(path, points, normals=None, colors=None):
    points = np.asarray(points, dtype=np.float32)
    fields = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    columns = [points[:, 0], points[:, 1], points[:, 2]]
    if normals is not None:
        normals = np.asarray(normals, dtype=np.float32)
        fields += [("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4")]
        columns += [normals[:, 0], normals[:, 1], normals[:, 2]]
    if colors is not None:
        colors = np.asarray(colors, dtype=np.uint8)
        names = ["red", "green", "blue", "alpha"][:colors.shape[1]]
        fields += [(n, "u1") for n in names]
        columns += [colors[:, i] for i in range(colors.shape[1])]
    records = np.empty(len(points), dtype=fields)
    for (name, _), column in zip(fields, columns):
        records[name] = column
    header = ["ply", "format binary_little_endian 1.0", "element vertex %d" % len(points)]
    for name, t in fields:
        header.append("property %s %s" % ("float" if t == "<f4" else "uchar", name))
    header.append("end_header")
    with open(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode("ascii"))
        f.write(records.tobytes())


def read_ply(path):
    """dict with points (N,3) float32 and, where present, normals, colors (N,C) uint8 and
    faces (M,3) int64."""
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    lines = data[:end].decode("ascii").splitlines()
    assert lines[0] == "ply" and lines[1].startswith("format binary_little_endian"), lines[:2]
    elements = []
    for line in lines[2:]:
        words = line.split()
        if words[0] == "element":
            elements.append([words[1], int(words[2]), []])
        elif words[0] == "property":
            elements[-1][2].append(words[1:])
    offset = end
    out = {}
    for name, count, props in elements:
        if name == "vertex":
            dtype = np.dtype([(p[1], _TYPES[p[0]]) for p in props])
            records = np.frombuffer(data, dtype=dtype, count=count, offset=offset)
            offset += dtype.itemsize * count
            out["points"] = np.stack([records[c] for c in "xyz"], axis=1).astype(np.float32)
            if "nx" in dtype.names:
                out["normals"] = np.stack([records[c] for c in ("nx", "ny", "nz")],
                                          axis=1).astype(np.float32)
            colors = [c for c in ("red", "green", "blue", "alpha") if c in dtype.names]
            if colors:
                out["colors"] = np.stack([records[c] for c in colors], axis=1).astype(np.uint8)
        elif name == "face":
            (_, count_type, index_type, _), = props
            dtype = np.dtype([("n", _TYPES[count_type]), ("v", _TYPES[index_type], (3,))])
            records = np.frombuffer(data, dtype=dtype, count=count, offset=offset)
            assert (records["n"] == 3).all(), "only triangles"
            offset += dtype.itemsize * count
            out["faces"] = records["v"].astype(np.int64)
        else:
            raise AssertionError("unexpected PLY element " + name)
    return out
