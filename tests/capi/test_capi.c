/* The C API (include/hfdraco/hfdraco_c.h) from plain C: encode, decode, report, metrics, and
 * the error paths (codes, messages, NULL outputs). Exit status 0 when every check passes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hfdraco/hfdraco_c.h"

static int failures = 0;

#define CHECK(cond)                                                      \
  do {                                                                   \
    if (!(cond)) {                                                       \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                        \
    }                                                                    \
  } while (0)

/* `call` fails with `code` and a message containing `text`. */
#define CHECK_FAILS(call, code, text)                                              \
  do {                                                                             \
    hfdraco_status status_ = (call);                                               \
    if (status_ != (code) || strstr(hfdraco_last_error(), (text)) == NULL) {       \
      fprintf(stderr, "%s:%d: %s: got %s \"%s\", expected %s containing \"%s\"\n", \
              __FILE__, __LINE__, #call, hfdraco_status_name(status_),             \
              hfdraco_last_error(), hfdraco_status_name(code), (text));            \
      ++failures;                                                                  \
    }                                                                              \
  } while (0)

#define CHECK_OK(call)                                                               \
  do {                                                                               \
    hfdraco_status status_ = (call);                                                 \
    if (status_ != HFDRACO_OK) {                                                     \
      fprintf(stderr, "%s:%d: %s: %s \"%s\"\n", __FILE__, __LINE__, #call,           \
              hfdraco_status_name(status_), hfdraco_last_error());                   \
      ++failures;                                                                    \
    }                                                                                \
  } while (0)

enum { kPoints = 2000 };

/* A bumpy unit sphere (Fibonacci lattice) with its normals and colours. */
static void MakeSphere(float *xyz, float *normals, unsigned char *rgb) {
  for (int i = 0; i < kPoints; ++i) {
    const double phi = acos(1.0 - 2.0 * (i + 0.5) / kPoints);
    const double theta = 3.14159265358979 * (1.0 + sqrt(5.0)) * (i + 0.5);
    const double n[3] = {cos(theta) * sin(phi), sin(theta) * sin(phi), cos(phi)};
    const double r = 1.0 + 0.05 * sin(4 * theta) * sin(3 * phi);
    for (int c = 0; c < 3; ++c) {
      xyz[3 * i + c] = (float)(r * n[c]);
      normals[3 * i + c] = (float)n[c];
      rgb[3 * i + c] = (unsigned char)(127.5 + 127.0 * n[c]);
    }
  }
}

static double ReportValue(const hfdraco_report *report, const char *key) {
  double value = NAN;
  CHECK_OK(hfdraco_report_get(report, key, &value));
  return value;
}

static void TestErrorsOfConstruction(const float *xyz) {
  hfdraco_point_cloud *cloud = (hfdraco_point_cloud *)1;
  CHECK_FAILS(hfdraco_point_cloud_create(xyz, 0, &cloud), HFDRACO_INVALID_PARAMETER, "no points");
  CHECK(cloud == NULL);
  CHECK_FAILS(hfdraco_point_cloud_create(NULL, 10, &cloud), HFDRACO_INVALID_PARAMETER, "NULL");
  CHECK_FAILS(hfdraco_point_cloud_create(xyz, 10, NULL), HFDRACO_INVALID_PARAMETER, "NULL");

  float bad[9] = {0, 0, 0, 1, 1, 1, 2, 2, 2};
  bad[5] = NAN;
  CHECK_FAILS(hfdraco_point_cloud_create(bad, 3, &cloud), HFDRACO_INVALID_PARAMETER,
              "point 1 has a non-finite coordinate");
  CHECK(cloud == NULL);
  bad[5] = 1;
  CHECK_OK(hfdraco_point_cloud_create(bad, 3, &cloud));
  CHECK(strcmp(hfdraco_last_error(), "") == 0); /* cleared by a successful call */
  bad[7] = INFINITY;
  CHECK_FAILS(hfdraco_point_cloud_set_normals(cloud, bad), HFDRACO_INVALID_PARAMETER,
              "normal 2 has a non-finite component");
  CHECK(hfdraco_point_cloud_normals(cloud) == NULL);
  const unsigned char rgb[12] = {0};
  CHECK_FAILS(hfdraco_point_cloud_set_colors(cloud, rgb, 5), HFDRACO_INVALID_PARAMETER,
              "3 (RGB) or 4 (RGBA)");
  CHECK_OK(hfdraco_point_cloud_set_colors(cloud, rgb, 4));
  CHECK(hfdraco_point_cloud_color_components(cloud) == 4);
  CHECK(hfdraco_point_cloud_num_points(cloud) == 3);
  CHECK(strcmp(hfdraco_point_cloud_method(cloud), "") == 0);
  hfdraco_point_cloud_destroy(cloud);

  /* Destroying NULL and reading NULL handles is harmless. */
  hfdraco_point_cloud_destroy(NULL);
  hfdraco_encode_options_destroy(NULL);
  hfdraco_buffer_destroy(NULL);
  hfdraco_report_destroy(NULL);
  CHECK(hfdraco_point_cloud_num_points(NULL) == 0 && hfdraco_buffer_size(NULL) == 0);
  CHECK(hfdraco_report_key(NULL, 0) == NULL && isnan(hfdraco_report_value(NULL, 0)));
}

static void TestOptionErrors(const hfdraco_point_cloud *cloud) {
  hfdraco_encode_options *options = NULL;
  CHECK_OK(hfdraco_encode_options_create(&options));
  CHECK_FAILS(hfdraco_encode_options_set_method(options, "octree"), HFDRACO_INVALID_PARAMETER,
              "method must be heightfield, kd_tree, sequential or draco");
  CHECK_FAILS(hfdraco_encode_options_set_method(options, "edgebreaker"),
              HFDRACO_INVALID_PARAMETER, "method must be");
  CHECK_FAILS(hfdraco_encode_options_set(options, "speed", "3"), HFDRACO_INVALID_PARAMETER,
              "unknown option 'speed'");
  CHECK_FAILS(hfdraco_encode_options_set(options, "bpp", "fast"), HFDRACO_INVALID_PARAMETER,
              "option bpp=fast: expects a rate in (0, 1000]");
  CHECK_FAILS(hfdraco_encode_options_set_number(options, "bpp", 0), HFDRACO_INVALID_PARAMETER,
              "option bpp=0: expects a rate");
  CHECK_FAILS(hfdraco_encode_options_set_number(options, "levels", 9), HFDRACO_INVALID_PARAMETER,
              "expects an integer in 0..8");
  CHECK_FAILS(hfdraco_encode_options_set_number(options, "zero_padding", 2),
              HFDRACO_INVALID_PARAMETER, "is a switch");
  CHECK_FAILS(hfdraco_encode_options_set(options, "qp", "11.5"), HFDRACO_INVALID_PARAMETER,
              "option qp=11.5: expects an integer");

  /* Combinations are checked when encoding. */
  hfdraco_buffer *buffer = (hfdraco_buffer *)1;
  hfdraco_report *report = (hfdraco_report *)1;
  CHECK_OK(hfdraco_encode_options_set_number(options, "bpp", 2));
  CHECK_OK(hfdraco_encode_options_set_number(options, "psnr", 60));
  CHECK_FAILS(hfdraco_encode(cloud, options, &buffer, &report), HFDRACO_INVALID_PARAMETER,
              "give only one of -bpp, -bytes, -psnr, -all_bitplanes");
  CHECK(buffer == NULL && report == NULL);
  hfdraco_encode_options_destroy(options);

  CHECK_OK(hfdraco_encode_options_create(&options));
  CHECK_OK(hfdraco_encode_options_set_method(options, "kd_tree"));
  CHECK_OK(hfdraco_encode_options_set_number(options, "threads", 2));
  CHECK_FAILS(hfdraco_encode(cloud, options, &buffer, NULL), HFDRACO_INVALID_PARAMETER,
              "option threads only applies to method heightfield");
  hfdraco_encode_options_destroy(options);
  CHECK_OK(hfdraco_encode_options_create(&options));
  CHECK_OK(hfdraco_encode_options_set_method(options, "kd_tree"));
  CHECK_OK(hfdraco_encode_options_set(options, "zero_padding", "0"));  /* off: no conflict */
  CHECK_OK(hfdraco_encode_options_set_number(options, "qp", 31));
  CHECK_FAILS(hfdraco_encode(cloud, options, &buffer, NULL), HFDRACO_INVALID_PARAMETER,
              "30");
  CHECK_OK(hfdraco_encode_options_set_number(options, "qp", 12));
  CHECK_OK(hfdraco_encode(cloud, options, &buffer, NULL));
  CHECK(buffer != NULL && hfdraco_buffer_size(buffer) > 11);
  hfdraco_buffer_destroy(buffer);
  hfdraco_encode_options_destroy(options);

  CHECK_FAILS(hfdraco_encode(NULL, NULL, &buffer, NULL), HFDRACO_INVALID_PARAMETER, "NULL");
  CHECK_FAILS(hfdraco_encode(cloud, NULL, NULL, NULL), HFDRACO_INVALID_PARAMETER, "NULL");
}

static int log_lines = 0;
static void CountLine(const char *line, void *user) {
  if (line != NULL && line[0] != '\0' && user == &log_lines) ++log_lines;
}

static void TestHeightFieldRoundTrip(const hfdraco_point_cloud *cloud) {
  hfdraco_encode_options *options = NULL;
  CHECK_OK(hfdraco_encode_options_create(&options));
  /* Normals (Draco's sequential coder) take ~19 of the 40 bits, the colours (on the grid) ~7. */
  CHECK_OK(hfdraco_encode_options_set_number(options, "bpp", 40));
  CHECK_OK(hfdraco_encode_options_set(options, "threads", "2"));
  CHECK_OK(hfdraco_encode_options_set_log(options, CountLine, &log_lines));
  hfdraco_buffer *buffer = NULL;
  hfdraco_report *report = NULL;
  CHECK_OK(hfdraco_encode(cloud, options, &buffer, &report));
  if (buffer == NULL || report == NULL) return;
  CHECK(log_lines > 0);
  const size_t size = hfdraco_buffer_size(buffer);
  CHECK(memcmp(hfdraco_buffer_data(buffer), "DRACO", 5) == 0);
  CHECK(ReportValue(report, "file_bytes") == (double)size);
  CHECK(ReportValue(report, "input_points") == kPoints);
  CHECK(ReportValue(report, "target_met") == 1.0);
  CHECK(8.0 * size / kPoints <= 40.0);
  CHECK(ReportValue(report, "patches") >= 1);
  CHECK(strlen(hfdraco_report_text(report)) > 0);
  double unused = 0;
  CHECK_FAILS(hfdraco_report_get(report, "no_such_entry", &unused), HFDRACO_INVALID_PARAMETER,
              "no entry 'no_such_entry'");
  int found = 0;
  for (size_t i = 0; i < hfdraco_report_num_entries(report); ++i) {
    if (strcmp(hfdraco_report_key(report, i), "mask_bits") == 0) found = 1;
  }
  CHECK(found);
  CHECK(hfdraco_report_key(report, hfdraco_report_num_entries(report)) == NULL);

  /* Same options, same bytes (threads do not matter). */
  CHECK_OK(hfdraco_encode_options_set(options, "threads", "1"));
  hfdraco_buffer *again = NULL;
  CHECK_OK(hfdraco_encode(cloud, options, &again, NULL));
  CHECK(again != NULL && hfdraco_buffer_size(again) == size &&
        memcmp(hfdraco_buffer_data(again), hfdraco_buffer_data(buffer), size) == 0);
  hfdraco_buffer_destroy(again);

  hfdraco_point_cloud *decoded = NULL;
  CHECK_OK(hfdraco_decode(hfdraco_buffer_data(buffer), size, &decoded));
  if (decoded != NULL) {
    CHECK(strcmp(hfdraco_point_cloud_method(decoded), "heightfield") == 0);
    const size_t n = hfdraco_point_cloud_num_points(decoded);
    CHECK(n == (size_t)ReportValue(report, "output_points"));
    CHECK(n > kPoints / 2);
    CHECK(hfdraco_point_cloud_normals(decoded) != NULL); /* carried over */
    CHECK(hfdraco_point_cloud_color_components(decoded) == 3);
    CHECK(hfdraco_point_cloud_num_faces(decoded) == 0 && hfdraco_point_cloud_faces(decoded) == NULL);
    const float *p = hfdraco_point_cloud_positions(decoded);
    for (size_t i = 0; i < n; ++i) {
      const double r = sqrt(p[3 * i] * p[3 * i] + p[3 * i + 1] * p[3 * i + 1] +
                            p[3 * i + 2] * p[3 * i + 2]);
      /* The bumpy sphere has radii 0.95 .. 1.05. */
      if (!(r > 0.93 && r < 1.07)) {
        CHECK(r > 0.93 && r < 1.07);
        break;
      }
    }
    hfdraco_report *errors = NULL;
    CHECK_OK(hfdraco_compute_metrics(cloud, decoded, 2, 0, &errors));
    if (errors != NULL) {
      const double e_units = ReportValue(errors, "e_units");
      CHECK(e_units > 0 && e_units < 1000);
      CHECK(fabs(ReportValue(errors, "psnr") - 20 * log10(1e4 / e_units)) < 1e-9);
      CHECK(ReportValue(errors, "decoded_points") == (double)n);
    }
    hfdraco_report_destroy(errors);
    CHECK_OK(hfdraco_compute_metrics(cloud, cloud, 1, HFDRACO_METRICS_RAW_POINTS, &errors));
    if (errors != NULL) CHECK(ReportValue(errors, "hausdorff") == 0);
    hfdraco_report_destroy(errors);
    CHECK_FAILS(hfdraco_compute_metrics(cloud, decoded, 1, 8, &errors), HFDRACO_INVALID_PARAMETER,
                "unknown flags");
    CHECK(errors == NULL);
  }
  hfdraco_point_cloud_destroy(decoded);

  /* Damaged files: errors, never a crash. */
  CHECK_FAILS(hfdraco_decode(hfdraco_buffer_data(buffer), size / 2, &decoded), HFDRACO_ERROR, "");
  CHECK(decoded == NULL);
  CHECK(strlen(hfdraco_last_error()) > 0);
  hfdraco_buffer_destroy(buffer);
  hfdraco_report_destroy(report);
  hfdraco_encode_options_destroy(options);
}

static void TestKdTreeKeepsColors(const hfdraco_point_cloud *cloud) {
  hfdraco_encode_options *options = NULL;
  CHECK_OK(hfdraco_encode_options_create(&options));
  CHECK_OK(hfdraco_encode_options_set_method(options, "kd_tree"));
  CHECK_OK(hfdraco_encode_options_set_number(options, "qn", -1)); /* --skip NORMAL */
  hfdraco_buffer *buffer = NULL;
  hfdraco_report *report = NULL;
  CHECK_OK(hfdraco_encode(cloud, options, &buffer, &report));
  hfdraco_point_cloud *decoded = NULL;
  if (buffer != NULL) {
    CHECK(ReportValue(report, "normals_deleted") == 1.0);
    CHECK_OK(hfdraco_decode(hfdraco_buffer_data(buffer), hfdraco_buffer_size(buffer), &decoded));
  }
  if (decoded != NULL) {
    CHECK(strcmp(hfdraco_point_cloud_method(decoded), "kd_tree") == 0);
    CHECK(hfdraco_point_cloud_num_points(decoded) == kPoints);
    CHECK(hfdraco_point_cloud_normals(decoded) == NULL);
    CHECK(hfdraco_point_cloud_color_components(decoded) == 3);
    /* Sum of every colour byte: the kd-tree reorders points but keeps 8-bit colours. */
    long in_sum = 0, out_sum = 0;
    for (size_t i = 0; i < 3 * (size_t)kPoints; ++i) {
      in_sum += hfdraco_point_cloud_colors(cloud)[i];
      out_sum += hfdraco_point_cloud_colors(decoded)[i];
    }
    CHECK(in_sum == out_sum);
  }
  hfdraco_point_cloud_destroy(decoded);
  hfdraco_buffer_destroy(buffer);
  hfdraco_report_destroy(report);
  hfdraco_encode_options_destroy(options);
}

/* Encodes `cloud` with `options`; the decoded cloud (or NULL), the report in *report. */
static hfdraco_point_cloud *EncodeDecode(const hfdraco_point_cloud *cloud,
                                         const hfdraco_encode_options *options,
                                         hfdraco_report **report, size_t *size) {
  hfdraco_buffer *buffer = NULL;
  hfdraco_point_cloud *decoded = NULL;
  *report = NULL;
  CHECK_OK(hfdraco_encode(cloud, options, &buffer, report));
  if (buffer != NULL) {
    *size = hfdraco_buffer_size(buffer);
    CHECK_OK(hfdraco_decode(hfdraco_buffer_data(buffer), hfdraco_buffer_size(buffer), &decoded));
  }
  hfdraco_buffer_destroy(buffer);
  return decoded;
}

static void TestColorCodecs(const hfdraco_point_cloud *sphere) {
  /* The sphere's positions and colours (its normals would take most of a small rate). */
  hfdraco_point_cloud *cloud = NULL;
  CHECK_OK(hfdraco_point_cloud_create(hfdraco_point_cloud_positions(sphere), kPoints, &cloud));
  CHECK_OK(hfdraco_point_cloud_set_colors(cloud, hfdraco_point_cloud_colors(sphere), 3));
  if (cloud == NULL) return;
  hfdraco_encode_options *options = NULL;
  hfdraco_report *report = NULL;
  hfdraco_report *errors = NULL;
  size_t size = 0;
  double unused = 0;

  /* On the grid (the default, here set by the enum): the colours share the 12 bits. */
  CHECK_OK(hfdraco_encode_options_create(&options));
  CHECK_OK(hfdraco_encode_options_set_number(options, "bpp", 12));
  CHECK_OK(hfdraco_encode_options_set_color_codec(options, HFDRACO_COLOR_HEIGHTFIELD));
  CHECK_OK(hfdraco_encode_options_set_number(options, "color_weight", 2.5));
  hfdraco_point_cloud *decoded = EncodeDecode(cloud, options, &report, &size);
  if (decoded != NULL && report != NULL) {
    const double colour_bits = ReportValue(report, "colour_bits");
    CHECK(ReportValue(report, "colour_coded") == 1.0);
    CHECK(colour_bits > 0 && colour_bits < 8.0 * size);
    CHECK(ReportValue(report, "colour_layer_bits") <= colour_bits);
    CHECK(ReportValue(report, "colour_coding_mse") >= 0);
    CHECK(ReportValue(report, "colour_resampling_mse") >= 0);
    CHECK(ReportValue(report, "target_met") == 1.0 && 8.0 * size / kPoints <= 12.0);
    CHECK(ReportValue(report, "container_bits") + ReportValue(report, "stream_header_bits") +
              ReportValue(report, "patch_header_bits") + ReportValue(report, "mask_bits") +
              ReportValue(report, "layer_bits") + ReportValue(report, "wavelet_header_bits") +
              ReportValue(report, "wavelet_bits") + colour_bits ==
          8.0 * size);
    CHECK(hfdraco_point_cloud_color_components(decoded) == 3);
    CHECK(hfdraco_point_cloud_colors(decoded) != NULL);
    CHECK(hfdraco_point_cloud_normals(decoded) == NULL);
    CHECK_OK(hfdraco_compute_metrics(cloud, decoded, 2, 0, &errors));
    if (errors != NULL) {
      const double psnr_y = ReportValue(errors, "color_psnr_y");
      /* The sphere's colours are smooth: ~40 dB (~14 without colour bits), not above the
       * exact-colour bound. */
      CHECK(psnr_y > 30 && psnr_y < ReportValue(errors, "color_bound_psnr_y") + 1);
      CHECK(ReportValue(errors, "color_psnr_cb") > 30 && ReportValue(errors, "color_psnr_cr") > 30);
      CHECK(ReportValue(errors, "color_mse_y_decoded_to_original") >= 0);
      CHECK(ReportValue(errors, "color_mse_cr_original_to_decoded") >= 0);
    }
    hfdraco_report_destroy(errors);
    errors = NULL;
  }
  hfdraco_point_cloud_destroy(decoded);
  hfdraco_report_destroy(report);

  /* The colour share pinned: about 3 of the 12 bits per point. */
  CHECK_OK(hfdraco_encode_options_set_number(options, "color_bpp", 3));
  decoded = EncodeDecode(cloud, options, &report, &size);
  if (report != NULL) {
    const double colour_bpp = ReportValue(report, "colour_bits") / kPoints;
    CHECK(ReportValue(report, "colour_coded") == 1.0);
    CHECK(colour_bpp > 1.5 && colour_bpp <= 3.03);
  }
  hfdraco_point_cloud_destroy(decoded);
  hfdraco_report_destroy(report);

  /* Carried by Draco's coder: not coded on the grid, still 3-component colours. The enum and
   * the option text are the same option. */
  CHECK_OK(hfdraco_encode_options_set_number(options, "color_bpp", 11)); /* ignored by draco */
  CHECK_OK(hfdraco_encode_options_set_color_codec(options, HFDRACO_COLOR_DRACO));
  decoded = EncodeDecode(cloud, options, &report, &size);
  if (decoded != NULL && report != NULL) {
    CHECK(ReportValue(report, "colour_coded") == 0.0);
    CHECK(ReportValue(report, "colour_bits") == 0.0);
    CHECK(hfdraco_point_cloud_color_components(decoded) == 3);
    CHECK_OK(hfdraco_compute_metrics(cloud, decoded, 2, 0, &errors));
    if (errors != NULL) CHECK(ReportValue(errors, "color_psnr_y") > 25);
    hfdraco_report_destroy(errors);
    errors = NULL;
  }
  hfdraco_point_cloud_destroy(decoded);
  hfdraco_report_destroy(report);
  {
    hfdraco_encode_options *text = NULL;
    hfdraco_buffer *a = NULL, *b = NULL;
    CHECK_OK(hfdraco_encode_options_create(&text));
    CHECK_OK(hfdraco_encode_options_set_number(text, "bpp", 12));
    CHECK_OK(hfdraco_encode_options_set(text, "color_weight", "2.5"));
    CHECK_OK(hfdraco_encode_options_set(text, "color_bpp", "11"));
    CHECK_OK(hfdraco_encode_options_set(text, "color_codec", "draco"));
    CHECK_OK(hfdraco_encode(cloud, options, &a, NULL));
    CHECK_OK(hfdraco_encode(cloud, text, &b, NULL));
    CHECK(a != NULL && b != NULL && hfdraco_buffer_size(a) == hfdraco_buffer_size(b) &&
          memcmp(hfdraco_buffer_data(a), hfdraco_buffer_data(b), hfdraco_buffer_size(a)) == 0);
    hfdraco_buffer_destroy(a);
    hfdraco_buffer_destroy(b);
    hfdraco_encode_options_destroy(text);
  }
  hfdraco_encode_options_destroy(options);

  /* Bad values, refused by the setters with the tool's messages. */
  CHECK_OK(hfdraco_encode_options_create(&options));
  CHECK_FAILS(hfdraco_encode_options_set_number(options, "color_weight", -1),
              HFDRACO_INVALID_PARAMETER, "option color_weight=-1: expects a weight in [0, 1000]");
  CHECK_FAILS(hfdraco_encode_options_set_number(options, "color_weight", 1001),
              HFDRACO_INVALID_PARAMETER, "expects a weight in [0, 1000]");
  CHECK_FAILS(hfdraco_encode_options_set(options, "color_weight", "heavy"),
              HFDRACO_INVALID_PARAMETER, "option color_weight=heavy: expects a weight");
  CHECK_FAILS(hfdraco_encode_options_set_number(options, "color_bpp", 0),
              HFDRACO_INVALID_PARAMETER, "option color_bpp=0: expects bits per point in (0, 1000]");
  CHECK_FAILS(hfdraco_encode_options_set(options, "color_codec", "jpeg"),
              HFDRACO_INVALID_PARAMETER, "option color_codec=jpeg: expects heightfield or draco");
  CHECK_FAILS(hfdraco_encode_options_set_color_codec(options, (hfdraco_color_codec)7),
              HFDRACO_INVALID_PARAMETER,
              "color codec must be HFDRACO_COLOR_HEIGHTFIELD (0) or HFDRACO_COLOR_DRACO (1), "
              "not 7");
  CHECK_FAILS(hfdraco_encode_options_set_color_codec(NULL, HFDRACO_COLOR_DRACO),
              HFDRACO_INVALID_PARAMETER, "NULL");
  /* Combinations, refused when encoding: a colour share above the file's, a stock method. */
  hfdraco_buffer *buffer = (hfdraco_buffer *)1;
  CHECK_OK(hfdraco_encode_options_set_number(options, "bpp", 2));
  CHECK_OK(hfdraco_encode_options_set_number(options, "color_bpp", 3));
  CHECK_FAILS(hfdraco_encode(cloud, options, &buffer, NULL), HFDRACO_INVALID_PARAMETER,
              "colour bits per point must be below the file's bits per point");
  CHECK(buffer == NULL);
  hfdraco_encode_options_destroy(options);
  CHECK_OK(hfdraco_encode_options_create(&options));
  CHECK_OK(hfdraco_encode_options_set_method(options, "kd_tree"));
  CHECK_OK(hfdraco_encode_options_set_color_codec(options, HFDRACO_COLOR_DRACO));
  CHECK_FAILS(hfdraco_encode(cloud, options, &buffer, NULL), HFDRACO_INVALID_PARAMETER,
              "option color_codec only applies to method heightfield");
  hfdraco_encode_options_destroy(options);

  /* Colour metrics only where both sets have colours; the bound where the original has. */
  hfdraco_point_cloud *bare = NULL;
  CHECK_OK(hfdraco_point_cloud_create(hfdraco_point_cloud_positions(cloud), kPoints, &bare));
  CHECK_OK(hfdraco_compute_metrics(bare, cloud, 1, 0, &errors));
  if (errors != NULL) {
    CHECK_FAILS(hfdraco_report_get(errors, "color_psnr_y", &unused), HFDRACO_INVALID_PARAMETER,
                "no entry 'color_psnr_y'");
    CHECK_FAILS(hfdraco_report_get(errors, "color_bound_psnr_y", &unused),
                HFDRACO_INVALID_PARAMETER, "no entry");
  }
  hfdraco_report_destroy(errors);
  CHECK_OK(hfdraco_compute_metrics(cloud, bare, 1, 0, &errors));
  if (errors != NULL) {
    CHECK_FAILS(hfdraco_report_get(errors, "color_psnr_y", &unused), HFDRACO_INVALID_PARAMETER,
                "no entry");
    CHECK(isinf(ReportValue(errors, "color_bound_psnr_y"))); /* the same positions */
  }
  hfdraco_report_destroy(errors);
  CHECK_OK(hfdraco_compute_metrics(cloud, cloud, 1, 0, &errors));
  if (errors != NULL) {
    CHECK(isinf(ReportValue(errors, "color_psnr_y")) && ReportValue(errors, "color_psnr_y") > 0);
    CHECK(ReportValue(errors, "color_mse_cb_decoded_to_original") == 0);
  }
  hfdraco_report_destroy(errors);
  hfdraco_point_cloud_destroy(bare);
  hfdraco_point_cloud_destroy(cloud);
}

static void TestDecodeErrors(void) {
  hfdraco_point_cloud *decoded = (hfdraco_point_cloud *)1;
  CHECK_FAILS(hfdraco_decode("", 0, &decoded), HFDRACO_INVALID_PARAMETER, "empty");
  CHECK(decoded == NULL);
  CHECK_FAILS(hfdraco_decode("garbage bytes", 13, &decoded), HFDRACO_ERROR, "not a Draco file");
  CHECK_FAILS(hfdraco_decode("DRACO", 5, &decoded), HFDRACO_IO_ERROR,
              "shorter than the 11-byte header");
  CHECK_FAILS(hfdraco_decode(NULL, 4, &decoded), HFDRACO_INVALID_PARAMETER, "NULL");
  CHECK_FAILS(hfdraco_decode("DRACO", 5, NULL), HFDRACO_INVALID_PARAMETER, "NULL");
}

int main(void) {
  CHECK(hfdraco_c_api_version() == HFDRACO_C_API_VERSION);
  CHECK(strlen(hfdraco_version()) > 0);
  CHECK(strcmp(hfdraco_status_name(HFDRACO_INVALID_PARAMETER), "INVALID_PARAMETER") == 0);
  CHECK(strcmp(hfdraco_status_name((hfdraco_status)42), "UNKNOWN") == 0);

  static float xyz[3 * kPoints], normals[3 * kPoints];
  static unsigned char rgb[3 * kPoints];
  MakeSphere(xyz, normals, rgb);
  TestErrorsOfConstruction(xyz);

  hfdraco_point_cloud *cloud = NULL;
  CHECK_OK(hfdraco_point_cloud_create(xyz, kPoints, &cloud));
  if (cloud == NULL) return 1;
  CHECK_OK(hfdraco_point_cloud_set_normals(cloud, normals));
  CHECK_OK(hfdraco_point_cloud_set_colors(cloud, rgb, 3));
  CHECK(memcmp(hfdraco_point_cloud_positions(cloud), xyz, sizeof(xyz)) == 0);

  TestOptionErrors(cloud);
  TestHeightFieldRoundTrip(cloud);
  TestKdTreeKeepsColors(cloud);
  TestColorCodecs(cloud);
  TestDecodeErrors();
  hfdraco_point_cloud_destroy(cloud);

  if (failures) {
    fprintf(stderr, "test_capi: %d check(s) failed\n", failures);
    return 1;
  }
  printf("test_capi: all checks passed\n");
  return 0;
}
