/* hfdraco C API: a stable, plain-C entry point to the height-field point-cloud codec and to
 * Draco's stock point-cloud methods, for FFI users (Python ctypes, Blender, other languages).
 * Library: libhfdraco_c.so (CMake: find_package(hfdraco), target hfdraco::hfdraco_c).
 *
 *   hfdraco_point_cloud *pc = NULL;
 *   hfdraco_encode_options *options = NULL;
 *   hfdraco_buffer *drc = NULL;
 *   if (hfdraco_point_cloud_create(xyz, n, &pc) != HFDRACO_OK ||
 *       hfdraco_encode_options_create(&options) != HFDRACO_OK ||
 *       hfdraco_encode_options_set_number(options, "bpp", 2.0) != HFDRACO_OK ||
 *       hfdraco_encode(pc, options, &drc, NULL) != HFDRACO_OK)
 *     fprintf(stderr, "%s\n", hfdraco_last_error());
 *   ... hfdraco_buffer_data(drc), hfdraco_buffer_size(drc) ...
 *   hfdraco_buffer_destroy(drc); hfdraco_encode_options_destroy(options);
 *   hfdraco_point_cloud_destroy(pc);
 *
 * Conventions
 *  - Every object is an opaque handle made by a *_create function (or by hfdraco_encode,
 *    hfdraco_decode, hfdraco_compute_metrics) and released by its *_destroy function; destroying
 *    NULL does nothing. Pointers returned by accessors stay valid until the handle is destroyed.
 *  - Functions that can fail return an hfdraco_status (Draco's status codes). On failure the
 *    output handle is set to NULL and hfdraco_last_error() gives the message, in the calling
 *    thread, until that thread's next call into the library. No C++ exception leaves the library;
 *    no input makes it crash.
 *  - Handles may be used from several threads as long as one handle is not used by two threads at
 *    the same time (read-only accessors of a finished handle may be called concurrently).
 */
#ifndef HFDRACO_HFDRACO_C_H_
#define HFDRACO_HFDRACO_C_H_

#include <stddef.h>
#include <stdint.h>

#if defined(__GNUC__)
#define HFDRACO_C_EXPORT __attribute__((visibility("default")))
#else
#define HFDRACO_C_EXPORT
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Version of this interface; raised when a function is added (never changed or removed). */
#define HFDRACO_C_API_VERSION 2  /* 2: hfdraco_encode_options_set_color_codec */

/* Draco's draco::Status codes, plus out-of-memory. */
typedef enum hfdraco_status {
  HFDRACO_OK = 0,
  HFDRACO_ERROR = -1,               /* bad data (e.g. a damaged file) or an internal error */
  HFDRACO_IO_ERROR = -2,
  HFDRACO_INVALID_PARAMETER = -3,   /* an argument or an option is wrong */
  HFDRACO_UNSUPPORTED_VERSION = -4,
  HFDRACO_UNKNOWN_VERSION = -5,
  HFDRACO_UNSUPPORTED_FEATURE = -6,
  HFDRACO_OUT_OF_MEMORY = -100
} hfdraco_status;

HFDRACO_C_EXPORT int hfdraco_c_api_version(void);
/* The library's version, e.g. "0.1.0". */
HFDRACO_C_EXPORT const char *hfdraco_version(void);
/* Message of the last failed call in this thread ("" if none). Never NULL. */
HFDRACO_C_EXPORT const char *hfdraco_last_error(void);
/* "OK", "DRACO_ERROR", "IO_ERROR", "INVALID_PARAMETER", ... ("UNKNOWN" for other values). */
HFDRACO_C_EXPORT const char *hfdraco_status_name(hfdraco_status status);

/* ---- Point clouds: input of hfdraco_encode, output of hfdraco_decode. ---- */
typedef struct hfdraco_point_cloud hfdraco_point_cloud;

/* Copies `num_points` positions (x, y, z float32 triples). num_points must be > 0 (at most
 * 2^31 - 1); coordinates must be finite. */
HFDRACO_C_EXPORT hfdraco_status hfdraco_point_cloud_create(const float *positions,
                                                           size_t num_points,
                                                           hfdraco_point_cloud **out);
/* Copies num_points normals (float32 triples; finite), replacing any set before. */
HFDRACO_C_EXPORT hfdraco_status hfdraco_point_cloud_set_normals(hfdraco_point_cloud *cloud,
                                                                const float *normals);
/* Copies num_points colours of `components` (3 = RGB or 4 = RGBA) uint8 values each. */
HFDRACO_C_EXPORT hfdraco_status hfdraco_point_cloud_set_colors(hfdraco_point_cloud *cloud,
                                                               const uint8_t *colors,
                                                               int components);
HFDRACO_C_EXPORT void hfdraco_point_cloud_destroy(hfdraco_point_cloud *cloud);

HFDRACO_C_EXPORT size_t hfdraco_point_cloud_num_points(const hfdraco_point_cloud *cloud);
/* num_points * 3 floats, point by point. */
HFDRACO_C_EXPORT const float *hfdraco_point_cloud_positions(const hfdraco_point_cloud *cloud);
/* num_points * 3 floats, or NULL if the cloud has no normals. */
HFDRACO_C_EXPORT const float *hfdraco_point_cloud_normals(const hfdraco_point_cloud *cloud);
/* 0 if the cloud has no colours, else 3 or 4 (RGB, RGBA). */
HFDRACO_C_EXPORT int hfdraco_point_cloud_color_components(const hfdraco_point_cloud *cloud);
/* num_points * color_components bytes, or NULL. Colours decoded from other types than uint8
 * (float, uint16) are converted to 0..255; a 1- or 2-component colour is widened to RGB. */
HFDRACO_C_EXPORT const uint8_t *hfdraco_point_cloud_colors(const hfdraco_point_cloud *cloud);
/* Decoded meshes: the triangles (3 point indices each); 0 / NULL for point clouds. */
HFDRACO_C_EXPORT size_t hfdraco_point_cloud_num_faces(const hfdraco_point_cloud *cloud);
HFDRACO_C_EXPORT const uint32_t *hfdraco_point_cloud_faces(const hfdraco_point_cloud *cloud);
/* Decoded clouds: the file's encoding method ("heightfield", "kd_tree", "sequential",
 * "edgebreaker", ...); "" for a cloud made by hfdraco_point_cloud_create. */
HFDRACO_C_EXPORT const char *hfdraco_point_cloud_method(const hfdraco_point_cloud *cloud);

/* ---- Encoder options. ---- */
typedef struct hfdraco_encode_options hfdraco_encode_options;

HFDRACO_C_EXPORT hfdraco_status hfdraco_encode_options_create(hfdraco_encode_options **out);
HFDRACO_C_EXPORT void hfdraco_encode_options_destroy(hfdraco_encode_options *options);
/* "heightfield" (the default), "kd_tree", "sequential", or "draco" (Draco's own choice, what
 * hfdraco_encoder does without -method). */
HFDRACO_C_EXPORT hfdraco_status hfdraco_encode_options_set_method(hfdraco_encode_options *options,
                                                                  const char *method);
/* Sets an option by the name of its hfdraco_encoder flag without the dash, with the value as
 * that flag takes it (text); ranges and messages are the tool's. Same options, same bytes.
 *   every method:   qp qt qn qg cl (negative qt/qn/qg = skip that attribute, as --skip;
 *                   cl also sets how much of the height field's search runs, as the tool's)
 *   heightfield:    bpp bytes psnr all_bitplanes split_angle merge_angle max_patches scale
 *                   quality_metric trim_borders precompensate zero_padding levels
 *                   color_codec color_weight color_bpp report_errors threads
 * Colours (docs/colour.md): color_codec "heightfield" (the default: RGB colours are coded on
 * the patch grids and share the rate target with the geometry; RGBA stays with Draco's coder)
 * or "draco" (carried by Draco's attribute coder, as the other attributes); color_weight in
 * [0, 1000] (default 1: the split of the rate maximises geometry PSNR + weight x colour PSNR);
 * color_bpp in (0, 1000] pins the colour share instead (bits per input point, below bpp).
 * Switches (all_bitplanes, zero_padding) take "1" (on) or "0" (off). Setting a key again
 * replaces its value. A value out of range is refused here; options that do not fit together
 * (two rate targets, a height-field option with a stock method) are refused by hfdraco_encode. */
HFDRACO_C_EXPORT hfdraco_status hfdraco_encode_options_set(hfdraco_encode_options *options,
                                                           const char *key, const char *value);
/* The same with a number (integers for integer options; 0 or 1 for switches). */
HFDRACO_C_EXPORT hfdraco_status hfdraco_encode_options_set_number(
    hfdraco_encode_options *options, const char *key, double value);
/* Colour codec of the height-field method: the option color_codec by an enum (the same as
 * hfdraco_encode_options_set(options, "color_codec", "heightfield" or "draco")). */
typedef enum hfdraco_color_codec {
  HFDRACO_COLOR_HEIGHTFIELD = 0, /* coded on the patch grids (the default) */
  HFDRACO_COLOR_DRACO = 1        /* carried by Draco's attribute coder */
} hfdraco_color_codec;
/* INVALID_PARAMETER for a value that is neither. Since C API version 2. */
HFDRACO_C_EXPORT hfdraco_status hfdraco_encode_options_set_color_codec(
    hfdraco_encode_options *options, hfdraco_color_codec codec);
/* Progress lines of the height-field encoder (stage names and times); NULL for none. Calls
 * never overlap and all happen before hfdraco_encode returns. */
typedef void (*hfdraco_log_function)(const char *line, void *user_data);
HFDRACO_C_EXPORT hfdraco_status hfdraco_encode_options_set_log(hfdraco_encode_options *options,
                                                               hfdraco_log_function log,
                                                               void *user_data);

/* ---- Reports: named numbers (and a text), from hfdraco_encode and hfdraco_compute_metrics. ---- */
typedef struct hfdraco_report hfdraco_report;

HFDRACO_C_EXPORT size_t hfdraco_report_num_entries(const hfdraco_report *report);
/* Entry `index` (< num_entries): its name, or NULL out of range; its value, or NaN. */
HFDRACO_C_EXPORT const char *hfdraco_report_key(const hfdraco_report *report, size_t index);
HFDRACO_C_EXPORT double hfdraco_report_value(const hfdraco_report *report, size_t index);
/* The value named `key`; INVALID_PARAMETER if there is none. */
HFDRACO_C_EXPORT hfdraco_status hfdraco_report_get(const hfdraco_report *report, const char *key,
                                                   double *value);
/* Free text: the height-field encoder's per-stage report; "" otherwise. Never NULL. */
HFDRACO_C_EXPORT const char *hfdraco_report_text(const hfdraco_report *report);
HFDRACO_C_EXPORT void hfdraco_report_destroy(hfdraco_report *report);

/* ---- Encoding and decoding. ---- */
typedef struct hfdraco_buffer hfdraco_buffer;

HFDRACO_C_EXPORT const uint8_t *hfdraco_buffer_data(const hfdraco_buffer *buffer);
HFDRACO_C_EXPORT size_t hfdraco_buffer_size(const hfdraco_buffer *buffer);
HFDRACO_C_EXPORT void hfdraco_buffer_destroy(hfdraco_buffer *buffer);

/* Encodes `cloud` into a Draco file (.drc bytes). `options` may be NULL (height field, 2 bits
 * per point). `report` may be NULL; else it receives input_points, file_bytes, bits_per_point
 * and, for the height-field method, the fields of hfdraco::HeightFieldEncodeReport (patches,
 * output_points, mask_bits, wavelet_bits, target_met, measured_e_rms_units, ...), with the
 * colours coded on the grid: colour_coded (1 or 0), colour_bits (not in container_bits when
 * coded), colour_layer_bits (the point layer's part of them), colour_coding_mse and
 * colour_resampling_mse (the encoder's estimates, (6 Y + Cb + Cr) / 8 weighted, 8-bit units). */
HFDRACO_C_EXPORT hfdraco_status hfdraco_encode(const hfdraco_point_cloud *cloud,
                                               const hfdraco_encode_options *options,
                                               hfdraco_buffer **out, hfdraco_report **report);

/* Decodes any Draco file, height-field or stock, point cloud or mesh. */
HFDRACO_C_EXPORT hfdraco_status hfdraco_decode(const void *data, size_t size,
                                               hfdraco_point_cloud **out);

/* ---- Geometry error (hfdraco_metrics' numbers). ---- */
/* flags: MLS terms from the raw points instead of their projections (hfdraco_metrics
 * -raw_points). */
#define HFDRACO_METRICS_RAW_POINTS 1
/* Errors of `decoded` against `original`: bbox_diagonal, original_points, decoded_points,
 * rms_decoded_to_original, rms_original_to_decoded, e_rms, e_units (1e-4 d_B), psnr (+inf for
 * identical sets), mls_failures_decoded, mls_failures_original, d1_mse_*, d1_rms, d1_psnr,
 * d2_mse_*, d2_rms, d2_psnr, hausdorff, hausdorff_decoded_to_original,
 * hausdorff_original_to_decoded. Normals of either cloud serve D2, as in hfdraco_metrics.
 * Where both clouds have colours (their RGB; alpha is ignored), MPEG's colour error as in
 * hfdraco_metrics -json: color_mse_{y,cb,cr}_decoded_to_original,
 * color_mse_{y,cb,cr}_original_to_decoded, color_psnr_{y,cb,cr} (BT.709 Y'CbCr, 8-bit); where
 * `original` has colours, color_bound_psnr_{y,cb,cr} (the exact-colour bound: `decoded`'s
 * positions with the nearest original colours). threads <= 0: all cores. */
HFDRACO_C_EXPORT hfdraco_status hfdraco_compute_metrics(const hfdraco_point_cloud *original,
                                                        const hfdraco_point_cloud *decoded,
                                                        int threads, int flags,
                                                        hfdraco_report **out);

#ifdef __cplusplus
}  /* extern "C" */
#endif

#endif /* HFDRACO_HFDRACO_C_H_ */
