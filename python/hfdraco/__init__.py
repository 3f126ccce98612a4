"""hfdraco: the height-field point-cloud codec (Ochotta & Saupe 2004) as a Draco method.

    import numpy as np, hfdraco
    data = hfdraco.encode(points, bpp=2.0)           # points: (N, 3) array -> .drc bytes
    cloud = hfdraco.decode(data)                      # cloud.points: (M, 3) float32
    data = hfdraco.encode(points, colors=rgb, bpp=6)  # colours coded on the grid, in the 6 bits

Files are Draco containers (.drc): ``decode`` reads every Draco file, height-field or stock, and
``encode(..., method="kd_tree")`` writes Draco's own methods, byte for byte as hfdraco_encoder
(and draco_encoder) do with the same options.

Errors: ``TypeError`` for an array of an unusable type, ``ValueError`` for wrong shapes or values,
bad options and undecodable data (the library's message), ``MemoryError``, and ``RuntimeError``
for any other failure of the library. The GIL is released while the library works.

The module calls libhfdraco_c.so (the C API, include/hfdraco/hfdraco_c.h) through ctypes.
"""
import builtins as _builtins
import ctypes as _ctypes

import numpy as _np

from . import _capi

__all__ = ["encode", "encode_report", "decode", "metrics", "DecodedPointCloud", "DecodeError",
           "version"]

_lib = _capi.lib
__version__ = _lib.hfdraco_version().decode()


def version():
    """The library's version string."""
    return __version__


class DecodeError(ValueError):
    """The bytes are not a Draco file this library can decode (damaged, truncated, foreign)."""


class DecodedPointCloud:
    """A decoded Draco file.

    points:  (N, 3) float32
    normals: (N, 3) float32 or None
    colors:  (N, 3) or (N, 4) uint8 or None
    faces:   (M, 3) uint32 point indices for a mesh file, else None
    method:  the file's encoding method ("heightfield", "kd_tree", "sequential", ...)
    """

    __slots__ = ("points", "normals", "colors", "faces", "method")

    def __init__(self, points, normals=None, colors=None, faces=None, method=""):
        self.points = points
        self.normals = normals
        self.colors = colors
        self.faces = faces
        self.method = method

    def __len__(self):
        return len(self.points)

    def __repr__(self):
        parts = ["%d points" % len(self.points)]
        if self.normals is not None:
            parts.append("normals")
        if self.colors is not None:
            parts.append("colors (%d components)" % self.colors.shape[1])
        if self.faces is not None:
            parts.append("%d faces" % len(self.faces))
        return "DecodedPointCloud(%s, method=%r)" % (", ".join(parts), self.method)


# ---- Input arrays.

def _numeric_array(name, value):
    try:
        array = _np.asarray(value)
    except Exception as e:  # ragged lists and the like
        raise ValueError("%s: not an array (%s)" % (name, e)) from None
    if array.dtype.kind not in "iuf":
        raise TypeError("%s: expected real numbers (a float or integer array), got dtype %s" %
                        (name, array.dtype))
    return array


def _check_shape(name, array, columns, rows=None):
    if array.ndim != 2 or array.shape[1] not in columns:
        raise ValueError("%s must have shape (N, %s), got %s" %
                         (name, " or ".join(str(c) for c in columns), array.shape))
    if array.shape[0] == 0:
        raise ValueError("%s is empty (0 points)" % name)
    if rows is not None and array.shape[0] != rows:
        raise ValueError("%s has %d rows but points has %d" % (name, array.shape[0], rows))


def _float3(name, value, rows=None):
    array = _numeric_array(name, value)
    _check_shape(name, array, (3,), rows)
    with _np.errstate(over="ignore", invalid="ignore"):
        converted = _np.ascontiguousarray(array, dtype=_np.float32)
    finite = _np.isfinite(converted)
    if not finite.all():
        row = int(_np.argwhere(~finite.all(axis=1))[0][0])
        raise ValueError("%s[%d] = %s is not finite%s" %
                         (name, row, array[row].tolist(),
                          " in float32" if _np.isfinite(array[row]).all() else ""))
    return converted


def _colors(value, rows):
    array = _numeric_array("colors", value)
    _check_shape("colors", array, (3, 4), rows)
    if array.dtype == _np.uint8:
        return _np.ascontiguousarray(array)
    if array.dtype.kind == "f":
        if not _np.isfinite(array).all() or array.min() < 0 or array.max() > 1:
            raise ValueError("float colors must be finite and in [0, 1] (got %s .. %s); pass "
                             "uint8 for 0..255" % (array.min(), array.max()))
        return _np.ascontiguousarray(_np.rint(array * 255.0), dtype=_np.uint8)
    if array.min() < 0 or array.max() > 255:
        raise ValueError("integer colors must be in 0..255 (got %d .. %d)" %
                         (array.min(), array.max()))
    return _np.ascontiguousarray(array, dtype=_np.uint8)


def _pointer(array):
    return array.ctypes.data_as(_ctypes.c_void_p)


def _raise(status, context, decode=False):
    message = "%s: %s" % (context, _capi.last_error())
    if status == _capi.OUT_OF_MEMORY:
        raise MemoryError(message)
    if decode:
        raise DecodeError(message)
    if status == _capi.INVALID_PARAMETER:
        raise ValueError(message)
    raise RuntimeError("%s (%s)" % (message, _lib.hfdraco_status_name(status).decode()))


def _make_cloud(points, normals=None, colors=None, context="hfdraco"):
    """A C point-cloud handle (caller destroys it) from numpy-convertible arrays."""
    positions = _float3("points", points)
    rows = positions.shape[0]
    normal_array = None if normals is None else _float3("normals", normals, rows)
    color_array = None if colors is None else _colors(colors, rows)
    handle = _ctypes.c_void_p()
    status = _lib.hfdraco_point_cloud_create(_pointer(positions), rows, _ctypes.byref(handle))
    if status != _capi.OK:
        _raise(status, context)
    try:
        if normal_array is not None:
            status = _lib.hfdraco_point_cloud_set_normals(handle, _pointer(normal_array))
            if status != _capi.OK:
                _raise(status, context)
        if color_array is not None:
            status = _lib.hfdraco_point_cloud_set_colors(handle, _pointer(color_array),
                                                         color_array.shape[1])
            if status != _capi.OK:
                _raise(status, context)
    except BaseException:
        _lib.hfdraco_point_cloud_destroy(handle)
        raise
    return handle


# ---- Encoding.

# Python keyword -> C API option key (hfdraco_encoder's flag name without the dash).
_HEIGHTFIELD_OPTIONS = ("split_angle", "merge_angle", "max_patches", "scale", "precompensate",
                        "levels", "threads", "color_codec", "color_weight", "color_bpp")
_COLOR_CODECS = ("heightfield", "draco")


def _options(method, rates, qp, qt, qn, qg, cl, heightfield, log, color_codec=None):
    handle = _ctypes.c_void_p()
    status = _lib.hfdraco_encode_options_create(_ctypes.byref(handle))
    if status != _capi.OK:
        _raise(status, "hfdraco.encode")
    try:
        if not isinstance(method, str):
            raise TypeError("method must be a string, got %r" % (method,))
        status = _lib.hfdraco_encode_options_set_method(handle, method.encode())
        if status != _capi.OK:
            _raise(status, "hfdraco.encode")
        if color_codec is not None:
            if not isinstance(color_codec, str):
                raise TypeError("color_codec must be a string (%s), got %r" %
                                (" or ".join(_COLOR_CODECS), color_codec))
            # The library's message: "option color_codec=...: expects heightfield or draco".
            status = _lib.hfdraco_encode_options_set(handle, b"color_codec",
                                                     color_codec.encode())
            if status != _capi.OK:
                _raise(status, "hfdraco.encode")
        settings = [("qp", qp), ("qt", qt), ("qn", qn), ("qg", qg), ("cl", cl)]
        settings += list(rates.items()) + list(heightfield.items())
        for key, value in settings:
            if value is None or value is False:
                continue
            if value is True:
                value = 1
            if isinstance(value, (str, _builtins.bytes)) or not _np.isscalar(value):
                raise TypeError("%s must be a number, got %r" % (key, value))
            status = _lib.hfdraco_encode_options_set_number(handle, key.encode(), float(value))
            if status != _capi.OK:
                _raise(status, "hfdraco.encode")
        callback = None
        if log is not None:
            def callback_body(line, _user):
                log(line.decode("utf-8", "replace"))
            callback = _capi.LOG_FUNCTION(callback_body)
            _lib.hfdraco_encode_options_set_log(handle, callback, None)
    except BaseException:
        _lib.hfdraco_encode_options_destroy(handle)
        raise
    return handle, callback


def encode_report(points, normals=None, colors=None, method="heightfield", bpp=None, bytes=None,
                  psnr=None, all_bitplanes=False, qp=11, qt=10, qn=8, qg=8, cl=7,
                  split_angle=None, merge_angle=None, max_patches=None, scale=None,
                  precompensate=None, zero_padding=False, levels=None, threads=None, log=None,
                  color_codec=None, color_weight=None, color_bpp=None):
    """Like :func:`encode`, returning ``(data, report)``; report is a dict of numbers
    (input_points, file_bytes, bits_per_point and, for the height field, patches,
    output_points, mask_bits, wavelet_bits, target_met, measured_e_rms_units, seconds.<stage>,
    ...) plus "method" and "geometry_report" (text). The height field's colour entries keep
    the C++ report's names: colour_coded (1.0 when the colours were coded on the grid, else
    0.0), colour_bits (then not part of container_bits), colour_layer_bits (the point layer's
    part), colour_coding_mse and colour_resampling_mse (the encoder's estimates of the
    (6 Y + Cb + Cr) / 8 weighted squared error per point, 8-bit units)."""
    rates = {"bpp": bpp, "bytes": bytes, "psnr": psnr, "all_bitplanes": all_bitplanes}
    heightfield = {"split_angle": split_angle, "merge_angle": merge_angle,
                   "max_patches": max_patches, "scale": scale, "precompensate": precompensate,
                   "zero_padding": zero_padding, "levels": levels, "threads": threads,
                   "color_weight": color_weight, "color_bpp": color_bpp}
    options, callback = _options(method, rates, qp, qt, qn, qg, cl, heightfield, log,
                                 color_codec)
    cloud = None
    buffer = _ctypes.c_void_p()
    report = _ctypes.c_void_p()
    try:
        cloud = _make_cloud(points, normals, colors, "hfdraco.encode")
        status = _lib.hfdraco_encode(cloud, options, _ctypes.byref(buffer), _ctypes.byref(report))
        if status != _capi.OK:
            _raise(status, "hfdraco.encode")
        data = _ctypes.string_at(_lib.hfdraco_buffer_data(buffer), _lib.hfdraco_buffer_size(buffer))
        result = _capi.report_to_dict(report)
        result["method"] = method
        result["geometry_report"] = _lib.hfdraco_report_text(report).decode("utf-8", "replace")
        return data, result
    finally:
        _lib.hfdraco_buffer_destroy(buffer)
        _lib.hfdraco_report_destroy(report)
        if cloud is not None:
            _lib.hfdraco_point_cloud_destroy(cloud)
        _lib.hfdraco_encode_options_destroy(options)
        del callback


def encode(points, normals=None, colors=None, method="heightfield", bpp=None, bytes=None,
           psnr=None, all_bitplanes=False, qp=11, qt=10, qn=8, qg=8, cl=7, split_angle=None,
           merge_angle=None, max_patches=None, scale=None, precompensate=None,
           zero_padding=False, levels=None, threads=None, log=None, color_codec=None,
           color_weight=None, color_bpp=None):
    """Encodes a point cloud into Draco file bytes.

    points:  (N, 3) array of any real dtype (float64 is rounded to float32, Draco's type)
    normals: optional (N, 3) array; colors: optional (N, 3) or (N, 4) array, uint8 (0..255),
             other integers (0..255) or floats (0..1)
    method:  "heightfield" (this codec), "kd_tree" or "sequential" (Draco's), or "draco"
             (Draco's own choice, as hfdraco_encoder without -method)

    Height-field rate: at most one of bpp (bits per input point over the whole file; 2.0 when
    none is given), bytes (file size), psnr (quality target in dB, the paper's E_rms PSNR) or
    all_bitplanes=True. Other height-field knobs: split_angle, merge_angle (degrees),
    max_patches, scale (resampled points per input point), precompensate (iterations),
    zero_padding, levels (wavelet), threads (the bytes do not depend on it); log: a callable
    receiving progress lines.
    Height-field colours (RGB colors; RGBA stay with Draco's coder): color_codec "heightfield"
    (the default when None: coded on the patch grids, sharing the rate with the geometry) or
    "draco" (carried by Draco's attribute coder, as normals are); color_weight (0..1000,
    default 1: the split of the rate maximises geometry PSNR + color_weight x colour PSNR);
    color_bpp (> 0, at most 1000 and below bpp: pins the colour share in bits per input point
    instead). Like the other height-field options they are refused with Draco's methods.
    Every method: qp (position bits of Draco's methods, ignored by the height field), qt, qn,
    qg (attribute bits; negative = drop that attribute), cl (compression level 0..10; for the
    height field also how much of its grid search and trials run, as hfdraco_encoder -cl).
    The options are hfdraco_encoder's flags: the same options give the same bytes.
    """
    return encode_report(points, normals, colors, method, bpp, bytes, psnr, all_bitplanes, qp, qt,
                         qn, qg, cl, split_angle, merge_angle, max_patches, scale, precompensate,
                         zero_padding, levels, threads, log, color_codec=color_codec,
                         color_weight=color_weight, color_bpp=color_bpp)[0]


# ---- Decoding.

def _copy(pointer, shape, dtype):
    if not pointer:
        return None
    count = int(_np.prod(shape))
    array = _np.ctypeslib.as_array(pointer, shape=(count,)).reshape(shape)
    return array.astype(dtype, copy=True)


def _cloud_to_python(handle):
    n = _lib.hfdraco_point_cloud_num_points(handle)
    components = _lib.hfdraco_point_cloud_color_components(handle)
    faces = _lib.hfdraco_point_cloud_num_faces(handle)
    return DecodedPointCloud(
        points=_copy(_lib.hfdraco_point_cloud_positions(handle), (n, 3), _np.float32),
        normals=_copy(_lib.hfdraco_point_cloud_normals(handle), (n, 3), _np.float32),
        colors=(_copy(_lib.hfdraco_point_cloud_colors(handle), (n, components), _np.uint8)
                if components else None),
        faces=(_copy(_lib.hfdraco_point_cloud_faces(handle), (faces, 3), _np.uint32)
               if faces else None),
        method=_lib.hfdraco_point_cloud_method(handle).decode())


def decode(data):
    """Decodes Draco file bytes (bytes, bytearray, memoryview or a uint8 array) of any method
    into a :class:`DecodedPointCloud`. Raises DecodeError (a ValueError) for bad data."""
    if isinstance(data, str):
        raise TypeError("hfdraco.decode takes the file's bytes (open(path, 'rb').read()), "
                        "not a str")
    if isinstance(data, _np.ndarray):
        data = _np.ascontiguousarray(data).tobytes()
    elif not isinstance(data, _builtins.bytes):
        try:
            data = _builtins.bytes(memoryview(data))
        except TypeError:
            raise TypeError("hfdraco.decode takes bytes, got %s" % type(data).__name__) from None
    handle = _ctypes.c_void_p()
    status = _lib.hfdraco_decode(data, len(data), _ctypes.byref(handle))
    if status != _capi.OK:
        _raise(status, "hfdraco.decode", decode=True)
    try:
        return _cloud_to_python(handle)
    finally:
        _lib.hfdraco_point_cloud_destroy(handle)


# ---- Metrics.

def metrics(original, decoded, original_normals=None, decoded_normals=None, threads=0,
            raw_points=False, original_colors=None, decoded_colors=None):
    """hfdraco_metrics' numbers for `decoded` against `original` as a dict: the paper's E_rms
    (e_rms, e_units in 1e-4 of the bounding-box diagonal, psnr), MPEG D1/D2 (d1_rms, d1_psnr,
    d2_rms, d2_psnr, ...), Hausdorff distances, bbox_diagonal, point counts. Either set may be
    an (N, 3) array or a DecodedPointCloud (its normals then serve D2 and its colors the colour
    error, unless given). Where both sets have colours (as for encode; alpha is ignored):
    MPEG's colour PSNR, color_psnr_y, color_psnr_cb, color_psnr_cr (BT.709 Y'CbCr) and their
    color_mse_<channel>_decoded_to_original / _original_to_decoded; where the original has
    colours, color_bound_psnr_<channel> (decoded positions with the nearest original
    colours), as hfdraco_metrics -json."""
    def unpack(value, normals, colors):
        if isinstance(value, DecodedPointCloud):
            return (value.points, (value.normals if normals is None else normals),
                    (value.colors if colors is None else colors))
        return value, normals, colors

    original, original_normals, original_colors = unpack(original, original_normals,
                                                         original_colors)
    decoded, decoded_normals, decoded_colors = unpack(decoded, decoded_normals, decoded_colors)
    handles = []
    report = _ctypes.c_void_p()
    try:
        handles.append(_make_cloud(original, original_normals, original_colors,
                                   "hfdraco.metrics (original)"))
        handles.append(_make_cloud(decoded, decoded_normals, decoded_colors,
                                   "hfdraco.metrics (decoded)"))
        flags = _capi.METRICS_RAW_POINTS if raw_points else 0
        status = _lib.hfdraco_compute_metrics(handles[0], handles[1], int(threads), flags,
                                              _ctypes.byref(report))
        if status != _capi.OK:
            _raise(status, "hfdraco.metrics")
        return _capi.report_to_dict(report)
    finally:
        _lib.hfdraco_report_destroy(report)
        for handle in handles:
            _lib.hfdraco_point_cloud_destroy(handle)
