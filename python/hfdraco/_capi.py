"""ctypes bindings of libhfdraco_c.so (include/hfdraco/hfdraco_c.h).

ctypes releases the GIL for the duration of every call into the library, so encoding, decoding
and metrics run while other Python threads go on.
"""
import ctypes
import os

OK = 0
ERROR = -1
IO_ERROR = -2
INVALID_PARAMETER = -3
UNSUPPORTED_VERSION = -4
UNKNOWN_VERSION = -5
UNSUPPORTED_FEATURE = -6
OUT_OF_MEMORY = -100

METRICS_RAW_POINTS = 1
API_VERSION = 1


def _candidates():
    env = os.environ.get("HFDRACO_C_LIBRARY")
    if env:
        yield env
    here = os.path.dirname(os.path.abspath(__file__))
    yield os.path.join(here, "libhfdraco_c.so")  # the build tree: a copy beside the module
    try:
        from . import _libpath  # written by cmake --install
        yield _libpath.LIBRARY
    except ImportError:
        pass
    yield "libhfdraco_c.so.0"  # the dynamic loader's search path


def _load():
    errors = []
    for path in _candidates():
        if os.path.sep in path and not os.path.exists(path):
            errors.append(path + ": no such file")
            continue
        try:
            return ctypes.CDLL(path)
        except OSError as e:
            errors.append(str(e))
    raise ImportError("hfdraco: cannot load libhfdraco_c.so (set HFDRACO_C_LIBRARY to its path): " +
                      "; ".join(errors))


lib = _load()

_c = ctypes
_status = _c.c_int
_p = _c.c_void_p
_size = _c.c_size_t
_float_p = _c.POINTER(_c.c_float)
_u8_p = _c.POINTER(_c.c_uint8)
_u32_p = _c.POINTER(_c.c_uint32)

LOG_FUNCTION = _c.CFUNCTYPE(None, _c.c_char_p, _c.c_void_p)

_PROTOTYPES = {
    "hfdraco_c_api_version": (_c.c_int, []),
    "hfdraco_version": (_c.c_char_p, []),
    "hfdraco_last_error": (_c.c_char_p, []),
    "hfdraco_status_name": (_c.c_char_p, [_c.c_int]),
    "hfdraco_point_cloud_create": (_status, [_p, _size, _c.POINTER(_p)]),
    "hfdraco_point_cloud_set_normals": (_status, [_p, _p]),
    "hfdraco_point_cloud_set_colors": (_status, [_p, _p, _c.c_int]),
    "hfdraco_point_cloud_destroy": (None, [_p]),
    "hfdraco_point_cloud_num_points": (_size, [_p]),
    "hfdraco_point_cloud_positions": (_float_p, [_p]),
    "hfdraco_point_cloud_normals": (_float_p, [_p]),
    "hfdraco_point_cloud_color_components": (_c.c_int, [_p]),
    "hfdraco_point_cloud_colors": (_u8_p, [_p]),
    "hfdraco_point_cloud_num_faces": (_size, [_p]),
    "hfdraco_point_cloud_faces": (_u32_p, [_p]),
    "hfdraco_point_cloud_method": (_c.c_char_p, [_p]),
    "hfdraco_encode_options_create": (_status, [_c.POINTER(_p)]),
    "hfdraco_encode_options_destroy": (None, [_p]),
    "hfdraco_encode_options_set_method": (_status, [_p, _c.c_char_p]),
    "hfdraco_encode_options_set": (_status, [_p, _c.c_char_p, _c.c_char_p]),
    "hfdraco_encode_options_set_number": (_status, [_p, _c.c_char_p, _c.c_double]),
    "hfdraco_encode_options_set_log": (_status, [_p, LOG_FUNCTION, _p]),
    "hfdraco_report_num_entries": (_size, [_p]),
    "hfdraco_report_key": (_c.c_char_p, [_p, _size]),
    "hfdraco_report_value": (_c.c_double, [_p, _size]),
    "hfdraco_report_get": (_status, [_p, _c.c_char_p, _c.POINTER(_c.c_double)]),
    "hfdraco_report_text": (_c.c_char_p, [_p]),
    "hfdraco_report_destroy": (None, [_p]),
    "hfdraco_buffer_data": (_p, [_p]),
    "hfdraco_buffer_size": (_size, [_p]),
    "hfdraco_buffer_destroy": (None, [_p]),
    "hfdraco_encode": (_status, [_p, _p, _c.POINTER(_p), _c.POINTER(_p)]),
    "hfdraco_decode": (_status, [_p, _size, _c.POINTER(_p)]),
    "hfdraco_compute_metrics": (_status, [_p, _p, _c.c_int, _c.c_int, _c.POINTER(_p)]),
}

for _name, (_restype, _argtypes) in _PROTOTYPES.items():
    _f = getattr(lib, _name)
    _f.restype = _restype
    _f.argtypes = _argtypes

if lib.hfdraco_c_api_version() < API_VERSION:
    raise ImportError("hfdraco: libhfdraco_c.so has C API version %d, this module needs %d" %
                      (lib.hfdraco_c_api_version(), API_VERSION))


def last_error():
    return lib.hfdraco_last_error().decode("utf-8", "replace")


def report_to_dict(report):
    """The entries of an hfdraco_report handle as a dict (values: float)."""
    out = {}
    for i in range(lib.hfdraco_report_num_entries(report)):
        out[lib.hfdraco_report_key(report, i).decode()] = lib.hfdraco_report_value(report, i)
    return out
