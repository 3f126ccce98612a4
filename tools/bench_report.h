// Output of hfdraco_bench: the text table, CSV and an SVG rate-distortion plot.
#ifndef TOOLS_BENCH_REPORT_H_
#define TOOLS_BENCH_REPORT_H_

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace hfbench {

struct BenchRow {
  std::string codec;   // curve name: "kd_tree", "sequential", "heightfield"
  std::string params;  // e.g. "qp=11 cl=7"
  size_t bytes = 0;
  double bpp = 0;      // 8 * bytes / input points
  double e_units = 0;  // paper E_rms in 1e-4 d_B
  double psnr = 0;     // paper PSNR (dB)
  // Exact mesh error e_mesh_sym in 1e-4 d_B (docs/metrics.md); only where the input has faces.
  bool has_mesh = false;
  double e_mesh_sym_units = 0;
  double d1_psnr = 0, d2_psnr = 0;
  // MPEG colour PSNR (Y, Cb, Cr in dB; hfcore/colour_metrics.h); only where both the input and
  // the decoded points have colours. +infinity for equal colours.
  bool has_color = false;
  std::array<double, 3> color_psnr = {0, 0, 0};
  size_t points_in = 0, points_out = 0;
  double encode_ms = 0, decode_ms = 0;  // medians
  double peak_mib = -1;                 // peak resident memory of encode+decode, -1 = not measured
  // Codec-specific breakdown (name, value), printed after the row and written to CSV.
  std::vector<std::pair<std::string, std::string>> extra;
};

// Quoting for a CSV field and for SVG/XML text and attribute values.
std::string CsvEscape(const std::string &s);
std::string XmlEscape(const std::string &s);

// One line per row, aligned; `header` prints the column names first. With `with_mesh` the
// table has an e_mesh_sym column after PSNR, with `with_color` colour PSNR columns Y, Cb, Cr
// after D2 ("-" in rows without them).
std::string FormatTableHeader(bool with_mesh = false, bool with_color = false);
std::string FormatTableRow(const BenchRow &row, bool with_mesh = false, bool with_color = false);

// The CSV has an e_mesh_sym_1e-4dB column after psnr_db when any row has the mesh error, and
// color_{y,cb,cr}_psnr_db after d2_psnr_db when any row has colour PSNR.
bool WriteCsv(const std::string &path, const std::vector<BenchRow> &rows);

// bpp against PSNR, one polyline per codec, with axes, ticks and a legend.
bool WriteRateDistortionSvg(const std::string &path, const std::string &title,
                            const std::vector<BenchRow> &rows);

}  // namespace hfbench

#endif  // TOOLS_BENCH_REPORT_H_
