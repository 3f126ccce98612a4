#include "bench_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace hfbench {
namespace {

std::string Format(const char *fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `count` ticks over span.
double NiceStep(double span, int count) {
  const double raw = span / std::max(1, count);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double nice = norm < 1.5 ? 1 : norm < 3.5 ? 2 : norm < 7.5 ? 5 : 10;
  return nice * mag;
}

}  // namespace

std::string CsvEscape(const std::string &s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string XmlEscape(const std::string &s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string FormatTableHeader(bool with_mesh, bool with_color) {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "%-12s %-22s %10s %7s %9s %7s%s %7s %7s%s %9s %9s %9s %9s %8s",
                "codec", "params", "bytes", "bpp", "E_rms", "PSNR", with_mesh ? " e_mesh_sym" : "",
                "D1", "D2", with_color ? "       Y      Cb      Cr" : "", "pts_in", "pts_out",
                "enc_ms", "dec_ms", "peakMiB");
  return std::string(buf) + "\n" +
         std::string(12, ' ') + " " + std::string(22, ' ') +
         "                      (1e-4dB)   (dB)" + (with_mesh ? "   (1e-4dB)" : "") +
         "    (dB)    (dB)" + (with_color ? "    (dB)    (dB)    (dB)" : "") + "\n";
}

std::string FormatTableRow(const BenchRow &r, bool with_mesh, bool with_color) {
  char buf[512];
  const std::string mesh =
      !with_mesh ? std::string()
                 : " " + (r.has_mesh ? Format("%10.3f", r.e_mesh_sym_units) : std::string(9, ' ') + "-");
  std::string color;
  if (with_color) {
    for (double psnr : r.color_psnr)
      color += !r.has_color ? std::string(7, ' ') + "-"
               : std::isfinite(psnr) ? Format(" %7.2f", psnr)
                                     : std::string("     inf");
  }
  std::snprintf(buf, sizeof(buf),
                "%-12s %-22s %10zu %7.3f %9.3f %7.2f%s %7.2f %7.2f%s %9zu %9zu %9.1f %9.1f %8s",
                r.codec.c_str(), r.params.c_str(), r.bytes, r.bpp, r.e_units, r.psnr, mesh.c_str(),
                r.d1_psnr, r.d2_psnr, color.c_str(), r.points_in, r.points_out, r.encode_ms,
                r.decode_ms, r.peak_mib < 0 ? "-" : Format("%.1f", r.peak_mib).c_str());
  std::string line = buf;
  if (!r.extra.empty()) {
    line += "\n             ";
    for (const auto &kv : r.extra) line += " " + kv.first + "=" + kv.second;
  }
  return line;
}

bool WriteCsv(const std::string &path, const std::vector<BenchRow> &rows) {
  std::ofstream out(path);
  if (!out) return false;
  // Extra columns: the union of every row's extra keys, in first-seen order.
  std::vector<std::string> extra_keys;
  std::set<std::string> seen;
  for (const BenchRow &r : rows)
    for (const auto &kv : r.extra)
      if (seen.insert(kv.first).second) extra_keys.push_back(kv.first);
  bool with_mesh = false, with_color = false;
  for (const BenchRow &r : rows) {
    with_mesh = with_mesh || r.has_mesh;
    with_color = with_color || r.has_color;
  }
  out << "codec,params,bytes,bpp,e_rms_1e-4dB,psnr_db," << (with_mesh ? "e_mesh_sym_1e-4dB," : "")
      << "d1_psnr_db,d2_psnr_db,"
      << (with_color ? "color_y_psnr_db,color_cb_psnr_db,color_cr_psnr_db," : "")
      << "points_in,points_out,encode_ms,decode_ms,peak_mib";
  for (const std::string &k : extra_keys) out << "," << CsvEscape(k);
  out << "\n";
  for (const BenchRow &r : rows) {
    out << CsvEscape(r.codec) << "," << CsvEscape(r.params) << "," << r.bytes << ","
        << Format("%.5f", r.bpp) << "," << Format("%.5f", r.e_units) << ","
        << Format("%.4f", r.psnr) << ",";
    if (with_mesh) out << (r.has_mesh ? Format("%.5f", r.e_mesh_sym_units) : std::string()) << ",";
    out << Format("%.4f", r.d1_psnr) << "," << Format("%.4f", r.d2_psnr) << ",";
    if (with_color) {
      for (double psnr : r.color_psnr)
        out << (!r.has_color ? std::string() : std::isfinite(psnr) ? Format("%.4f", psnr) : "inf")
            << ",";
    }
    out << r.points_in << "," << r.points_out << ","
        << Format("%.2f", r.encode_ms) << "," << Format("%.2f", r.decode_ms) << ","
        << (r.peak_mib < 0 ? std::string() : Format("%.2f", r.peak_mib));
    std::map<std::string, std::string> extra(r.extra.begin(), r.extra.end());
    for (const std::string &k : extra_keys) out << "," << CsvEscape(extra[k]);
    out << "\n";
  }
  return static_cast<bool>(out);
}

bool WriteRateDistortionSvg(const std::string &path, const std::string &title,
                            const std::vector<BenchRow> &rows) {
  std::ofstream out(path);
  if (!out) return false;
  const double width = 860, height = 560, left = 80, right = 200, top = 50, bottom = 70;
  const double plot_w = width - left - right, plot_h = height - top - bottom;
  // Curves in first-seen order, points sorted by rate.
  std::vector<std::string> codecs;
  std::map<std::string, std::vector<std::pair<double, double>>> curves;
  double xmax = 0, ymin = 1e300, ymax = -1e300;
  for (const BenchRow &r : rows) {
    if (!std::isfinite(r.psnr) || !std::isfinite(r.bpp)) continue;
    if (!curves.count(r.codec)) codecs.push_back(r.codec);
    curves[r.codec].push_back({r.bpp, r.psnr});
    xmax = std::max(xmax, r.bpp);
    ymin = std::min(ymin, r.psnr);
    ymax = std::max(ymax, r.psnr);
  }
  if (codecs.empty()) {
    xmax = 1;
    ymin = 0;
    ymax = 1;
  }
  const double xstep = NiceStep(xmax, 8);
  xmax = std::ceil(xmax / xstep + 1e-9) * xstep;
  const double ystep = NiceStep(std::max(1.0, ymax - ymin), 8);
  ymin = std::floor(ymin / ystep) * ystep;
  ymax = std::ceil(ymax / ystep + 1e-9) * ystep;
  if (ymax <= ymin) ymax = ymin + ystep;
  auto px = [&](double x) { return left + plot_w * x / xmax; };
  auto py = [&](double y) { return top + plot_h * (1.0 - (y - ymin) / (ymax - ymin)); };

  static const char *kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                   "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\""
      << height << "\" font-family=\"sans-serif\" font-size=\"13\">\n";
  out << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  out << "<text x=\"" << left + plot_w / 2 << "\" y=\"28\" text-anchor=\"middle\" "
      << "font-size=\"16\">" << XmlEscape(title) << "</text>\n";
  // Grid and ticks.
  for (double x = 0; x <= xmax + 1e-9; x += xstep) {
    out << "<line x1=\"" << px(x) << "\" y1=\"" << top << "\" x2=\"" << px(x) << "\" y2=\""
        << top + plot_h << "\" stroke=\"#e0e0e0\"/>\n";
    out << "<text x=\"" << px(x) << "\" y=\"" << top + plot_h + 18
        << "\" text-anchor=\"middle\">" << Format(xstep < 1 ? "%.1f" : "%.0f", x) << "</text>\n";
  }
  for (double y = ymin; y <= ymax + 1e-9; y += ystep) {
    out << "<line x1=\"" << left << "\" y1=\"" << py(y) << "\" x2=\"" << left + plot_w
        << "\" y2=\"" << py(y) << "\" stroke=\"#e0e0e0\"/>\n";
    out << "<text x=\"" << left - 8 << "\" y=\"" << py(y) + 4 << "\" text-anchor=\"end\">"
        << Format("%.0f", y) << "</text>\n";
  }
  out << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << plot_w << "\" height=\""
      << plot_h << "\" fill=\"none\" stroke=\"black\"/>\n";
  out << "<text x=\"" << left + plot_w / 2 << "\" y=\"" << height - 22
      << "\" text-anchor=\"middle\">bits per input point (bpp)</text>\n";
  out << "<text transform=\"translate(24," << top + plot_h / 2
      << ") rotate(-90)\" text-anchor=\"middle\">PSNR of E_rms (dB, peak = bbox diagonal)</text>\n";
  // Curves and legend.
  for (size_t c = 0; c < codecs.size(); ++c) {
    const char *colour = kColours[c % 8];
    auto pts = curves[codecs[c]];
    std::sort(pts.begin(), pts.end());
    out << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"";
    for (const auto &p : pts) out << px(p.first) << "," << py(p.second) << " ";
    out << "\"/>\n";
    for (const auto &p : pts)
      out << "<circle cx=\"" << px(p.first) << "\" cy=\"" << py(p.second) << "\" r=\"3.5\" fill=\""
          << colour << "\"/>\n";
    const double ly = top + 20 + 22 * c;
    out << "<line x1=\"" << left + plot_w + 16 << "\" y1=\"" << ly << "\" x2=\"" << left + plot_w + 46
        << "\" y2=\"" << ly << "\" stroke=\"" << colour << "\" stroke-width=\"2\"/>\n";
    out << "<circle cx=\"" << left + plot_w + 31 << "\" cy=\"" << ly << "\" r=\"3.5\" fill=\""
        << colour << "\"/>\n";
    out << "<text x=\"" << left + plot_w + 54 << "\" y=\"" << ly + 4 << "\">"
        << XmlEscape(codecs[c]) << "</text>\n";
  }
  out << "</svg>\n";
  return static_cast<bool>(out);
}

}  // namespace hfbench
