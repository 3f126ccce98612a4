#include "bench_scaling.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>

#include "bench_report.h"
#include "bumpy_sphere.h"
#include "draco/core/decoder_buffer.h"
#include "draco/core/encoder_buffer.h"
#include "draco/core/status.h"
#include "draco_ext/decode.h"
#include "draco_ext/stock_encode.h"
#include "hfcore/heap.h"
#include "hfdraco/hfdraco.h"

namespace hfbench {
namespace {

constexpr double kMaxMillions = 50.0;  // hfdraco_make_surface's cap
constexpr long kMinPoints = 100;
constexpr double kMemoryTargetBytesPerPoint = 300.0;  // issue 12, drawn in the plot

struct ScalingCodec {
  std::string codec, params;
  std::function<draco::Status(const draco::PointCloud &, draco::EncoderBuffer *)> encode;
};

struct ScalingRow {
  std::string codec, params;
  long points = 0;
  size_t bytes = 0, points_out = 0;
  double bpp = 0, encode_s = 0, decode_s = 0;
  double encode_cpu_s = 0;  // CPU time (all threads): what a loaded machine does not inflate
  double encode_peak_mib = -1, decode_peak_mib = -1;  // -1: not measured
  double time_ratio = 0;  // encode time per point / the smallest size's (same codec)
  double PerPoint(double mib) const {  // bytes per input point, -1 if not measured
    return mib < 0 ? -1 : mib * 1048576.0 / points;
  }
  double EncodeUsPerPoint() const { return 1e6 * encode_s / points; }
  double DecodeUsPerPoint() const { return 1e6 * decode_s / points; }
};

double NowSeconds() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

double CpuSeconds() {
  struct rusage usage;
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  auto seconds = [](const timeval &t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// "-" for a figure not measured (negative).
std::string Measured(double value, const char *fmt) {
  if (value < 0) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), fmt, value);
  return buf;
}

std::vector<ScalingCodec> BuildCodecs(const ScalingOptions &o) {
  std::vector<ScalingCodec> codecs;
  hfdraco::HeightFieldEncoderOptions ho;
  ho.bits_per_point = o.bits_per_point;
  ho.threads = o.threads;
  ho.sampling_scale = o.sampling_scale;
  ho.compression_level = o.heightfield_level;
  char params[64];
  if (o.sampling_scale > 0)
    std::snprintf(params, sizeof(params), "bpp=%g,scale=%g", o.bits_per_point, o.sampling_scale);
  else
    std::snprintf(params, sizeof(params), "bpp=%g", o.bits_per_point);
  if (o.heightfield_level != 7)
    std::snprintf(params + std::strlen(params), sizeof(params) - std::strlen(params), ",cl=%d",
                  o.heightfield_level);
  codecs.push_back({"heightfield", params,
                    [ho](const draco::PointCloud &pc, draco::EncoderBuffer *out) {
                      return hfdraco::EncodeHeightField(pc, ho, out);
                    }});
  hfdraco::StockEncodeOptions so;
  so.method = hfdraco::StockMethod::kKdTree;
  so.position_quantization_bits = 11;
  so.compression_level = o.compression_level;
  so.encode_as_point_cloud = true;
  codecs.push_back({"kd_tree", "qp=11 cl=" + std::to_string(o.compression_level),
                    [so](const draco::PointCloud &pc, draco::EncoderBuffer *out) {
                      // StockEncode modifies its input (as draco_encoder does): work on a copy,
                      // which therefore counts in kd_tree's peak.
                      draco::PointCloud copy;
                      copy.Copy(pc);
                      return hfdraco::StockEncode(so, &copy, out);
                    }});
  return codecs;
}

std::string FormatHeader() {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "%-12s %-12s %9s %10s %6s %9s %9s %9s %8s %9s %9s %9s %9s %9s %6s\n",
                "codec", "params", "points", "bytes", "bpp", "pts_out", "enc_s", "enc_cpu_s",
                "dec_s", "enc_MiB",
                "enc_B/pt", "dec_MiB", "dec_B/pt", "enc_us/pt", "ratio");
  return buf;
}

std::string FormatRow(const ScalingRow &r) {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "%-12s %-12s %9ld %10zu %6.3f %9zu %9.3f %9.3f %8.3f %9s %9s %9s %9s %9.3f %6.2f",
                r.codec.c_str(), r.params.c_str(), r.points, r.bytes, r.bpp, r.points_out,
                r.encode_s, r.encode_cpu_s, r.decode_s,
                Measured(r.encode_peak_mib, "%.1f").c_str(),
                Measured(r.PerPoint(r.encode_peak_mib), "%.1f").c_str(),
                Measured(r.decode_peak_mib, "%.1f").c_str(),
                Measured(r.PerPoint(r.decode_peak_mib), "%.1f").c_str(), r.EncodeUsPerPoint(),
                r.time_ratio);
  return buf;
}

bool WriteScalingCsv(const std::string &path, const std::vector<ScalingRow> &rows) {
  std::ofstream out(path);
  if (!out) return false;
  out << "codec,params,points,bytes,bpp,points_out,encode_s,encode_cpu_s,decode_s,encode_peak_mib,"
         "encode_peak_bytes_per_point,decode_peak_mib,decode_peak_bytes_per_point,"
         "encode_us_per_point,decode_us_per_point,encode_time_ratio\n";
  auto number = [](double v, const char *fmt) {
    if (v < 0) return std::string();  // not measured
    char buf[32];
    std::snprintf(buf, sizeof(buf), fmt, v);
    return std::string(buf);
  };
  for (const ScalingRow &r : rows) {
    out << CsvEscape(r.codec) << "," << CsvEscape(r.params) << "," << r.points << "," << r.bytes
        << "," << number(r.bpp, "%.5f") << "," << r.points_out << ","
        << number(r.encode_s, "%.4f") << "," << number(r.encode_cpu_s, "%.4f") << ","
        << number(r.decode_s, "%.4f") << ","
        << number(r.encode_peak_mib, "%.2f") << ","
        << number(r.PerPoint(r.encode_peak_mib), "%.2f") << ","
        << number(r.decode_peak_mib, "%.2f") << ","
        << number(r.PerPoint(r.decode_peak_mib), "%.2f") << ","
        << number(r.EncodeUsPerPoint(), "%.4f") << "," << number(r.DecodeUsPerPoint(), "%.4f")
        << "," << number(r.time_ratio, "%.4f") << "\n";
  }
  return static_cast<bool>(out);
}

// ---- Log-log SVG plot ----

struct Series {
  std::string name;
  std::string colour;
  bool dashed = false;
  std::vector<std::pair<double, double>> points;  // (x, y), both > 0
};

// Whole decades covering [lo, hi] (at least one).
struct LogRange {
  double lo = 0, hi = 1;  // log10 of the ends
  void Cover(double min_value, double max_value) {
    lo = std::floor(std::log10(min_value));
    hi = std::max(lo + 1, std::ceil(std::log10(max_value) - 1e-9));
  }
  double Fraction(double v) const { return (std::log10(v) - lo) / (hi - lo); }
};

std::string TickLabel(double v, bool with_suffix) {
  char buf[32];
  if (with_suffix && v >= 1e6) {
    std::snprintf(buf, sizeof(buf), "%gM", v / 1e6);
  } else if (with_suffix && v >= 1e3) {
    std::snprintf(buf, sizeof(buf), "%gk", v / 1e3);
  } else {
    std::snprintf(buf, sizeof(buf), "%g", v);
  }
  return buf;
}

// One log-log panel: grid at 1..9 x each decade, labels at the decades (and at 2 and 5 when
// the range is a single decade, else the axis would carry only two numbers).
void WritePanel(std::ostream &out, double left, double top, double w, double h,
                const LogRange &xr, const std::string &y_label, const std::vector<Series> &series,
                double reference_y, const std::string &reference_label) {
  LogRange yr;
  double ymin = reference_y > 0 ? reference_y : 1e300, ymax = reference_y > 0 ? reference_y : 0;
  for (const Series &s : series)
    for (const auto &p : s.points) {
      ymin = std::min(ymin, p.second);
      ymax = std::max(ymax, p.second);
    }
  if (ymax <= 0) ymin = 1, ymax = 10;
  yr.Cover(ymin, ymax);
  auto px = [&](double x) { return left + w * xr.Fraction(x); };
  auto py = [&](double y) { return top + h * (1.0 - yr.Fraction(y)); };
  auto grid = [&](const LogRange &r, bool is_x) {
    const bool single = r.hi - r.lo <= 1;
    for (int e = static_cast<int>(r.lo); e <= static_cast<int>(r.hi); ++e) {
      for (int m = 1; m <= 9; ++m) {
        const double v = m * std::pow(10.0, e);
        if (std::log10(v) > r.hi + 1e-9) break;
        const bool label = m == 1 || (single && (m == 2 || m == 5));
        const char *stroke = m == 1 ? "#c8c8c8" : "#ececec";
        if (is_x) {
          out << "<line x1=\"" << px(v) << "\" y1=\"" << top << "\" x2=\"" << px(v)
              << "\" y2=\"" << top + h << "\" stroke=\"" << stroke << "\"/>\n";
          if (label)
            out << "<text x=\"" << px(v) << "\" y=\"" << top + h + 18
                << "\" text-anchor=\"middle\">" << TickLabel(v, true) << "</text>\n";
        } else {
          out << "<line x1=\"" << left << "\" y1=\"" << py(v) << "\" x2=\"" << left + w
              << "\" y2=\"" << py(v) << "\" stroke=\"" << stroke << "\"/>\n";
          if (label)
            out << "<text x=\"" << left - 8 << "\" y=\"" << py(v) + 4
                << "\" text-anchor=\"end\">" << TickLabel(v, false) << "</text>\n";
        }
      }
    }
  };
  grid(xr, true);
  grid(yr, false);
  out << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << w << "\" height=\"" << h
      << "\" fill=\"none\" stroke=\"black\"/>\n";
  out << "<text transform=\"translate(" << left - 58 << "," << top + h / 2
      << ") rotate(-90)\" text-anchor=\"middle\">" << XmlEscape(y_label) << "</text>\n";
  if (reference_y > 0) {
    out << "<line x1=\"" << left << "\" y1=\"" << py(reference_y) << "\" x2=\"" << left + w
        << "\" y2=\"" << py(reference_y)
        << "\" stroke=\"#555555\" stroke-width=\"1.5\" stroke-dasharray=\"2,4\"/>\n";
    out << "<text x=\"" << left + 6 << "\" y=\"" << py(reference_y) - 5
        << "\" fill=\"#555555\">" << XmlEscape(reference_label) << "</text>\n";
  }
  size_t legend = 0;
  for (const Series &s : series) {
    const std::string dash = s.dashed ? "\" stroke-dasharray=\"7,4" : "";
    if (!s.points.empty()) {
      out << "<polyline fill=\"none\" stroke=\"" << s.colour << dash
          << "\" stroke-width=\"2\" points=\"";
      for (const auto &p : s.points) out << px(p.first) << "," << py(p.second) << " ";
      out << "\"/>\n";
      for (const auto &p : s.points)
        out << "<circle cx=\"" << px(p.first) << "\" cy=\"" << py(p.second)
            << "\" r=\"3.5\" fill=\"" << s.colour << "\"/>\n";
    }
    const double ly = top + 16 + 22 * legend++;
    out << "<line x1=\"" << left + w + 16 << "\" y1=\"" << ly << "\" x2=\"" << left + w + 46
        << "\" y2=\"" << ly << "\" stroke=\"" << s.colour << dash << "\" stroke-width=\"2\"/>\n";
    out << "<text x=\"" << left + w + 54 << "\" y=\"" << ly + 4 << "\">"
        << XmlEscape(s.name + (s.points.empty() ? " (not measured)" : "")) << "</text>\n";
  }
}

bool WriteScalingSvg(const std::string &path, const std::vector<ScalingRow> &rows) {
  std::ofstream out(path);
  if (!out) return false;
  const double width = 900, left = 90, right = 230, top = 50, panel_h = 240, gap = 70,
               bottom = 60;
  const double plot_w = width - left - right;
  const double height = top + panel_h + gap + panel_h + bottom;
  // Series per codec in first-seen order; rows come smallest size first.
  std::vector<std::string> codecs;
  for (const ScalingRow &r : rows)
    if (std::find(codecs.begin(), codecs.end(), r.codec) == codecs.end())
      codecs.push_back(r.codec);
  static const char *kColours[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e"};
  std::vector<Series> time, memory;
  double xmin = 1e300, xmax = 0;
  for (size_t c = 0; c < codecs.size(); ++c) {
    const std::string colour = kColours[c % 4];
    Series enc_t{codecs[c] + " encode", colour, false, {}};
    Series dec_t{codecs[c] + " decode", colour, true, {}};
    Series enc_m = enc_t, dec_m = dec_t;
    for (const ScalingRow &r : rows) {
      if (r.codec != codecs[c]) continue;
      const double n = static_cast<double>(r.points);
      xmin = std::min(xmin, n);
      xmax = std::max(xmax, n);
      // A zero time (clock resolution) has no place on a log axis.
      if (r.encode_s > 0) enc_t.points.push_back({n, r.EncodeUsPerPoint()});
      if (r.decode_s > 0) dec_t.points.push_back({n, r.DecodeUsPerPoint()});
      if (r.encode_peak_mib > 0) enc_m.points.push_back({n, r.PerPoint(r.encode_peak_mib)});
      if (r.decode_peak_mib > 0) dec_m.points.push_back({n, r.PerPoint(r.decode_peak_mib)});
    }
    time.push_back(enc_t);
    time.push_back(dec_t);
    memory.push_back(enc_m);
    memory.push_back(dec_m);
  }
  if (xmax <= 0) xmin = 1e3, xmax = 1e6;
  LogRange xr;
  xr.Cover(xmin, xmax);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\""
      << height << "\" font-family=\"sans-serif\" font-size=\"13\">\n";
  out << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  out << "<text x=\"" << left + plot_w / 2 << "\" y=\"28\" text-anchor=\"middle\" "
      << "font-size=\"16\">Cost per point on generated surfaces (log-log)</text>\n";
  WritePanel(out, left, top, plot_w, panel_h, xr, "time per point (µs)", time, 0, "");
  WritePanel(out, left, top + panel_h + gap, plot_w, panel_h, xr,
             "peak memory per input point (bytes)", memory, kMemoryTargetBytesPerPoint,
             "target: 300 bytes per point");
  out << "<text x=\"" << left + plot_w / 2 << "\" y=\"" << height - 18
      << "\" text-anchor=\"middle\">input points</text>\n";
  out << "</svg>\n";
  return static_cast<bool>(out);
}

}  // namespace

std::vector<double> DefaultScalingSizes() { return {0.25, 1, 4, 8}; }

std::string ParseScalingSizes(const std::string &list, std::vector<double> *millions) {
  millions->clear();
  if (list == "default") {
    *millions = DefaultScalingSizes();
    return "";
  }
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, comma - start);
    char *end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v)) {
      return "bad size '" + item +
             "' in -scaling (millions of points, e.g. 0.25,1,4,8, or default).";
    }
    if (!(v > 0) || v > kMaxMillions) {
      return "-scaling size '" + item +
             "' is out of range (more than 0, at most 50 million points).";
    }
    if (std::llround(v * 1e6) < kMinPoints) {
      return "-scaling size '" + item + "' is below " + std::to_string(kMinPoints) + " points.";
    }
    millions->push_back(v);
    start = comma + 1;
  }
  std::sort(millions->begin(), millions->end());
  millions->erase(std::unique(millions->begin(), millions->end()), millions->end());
  return "";
}

bool RunInChild(const std::function<bool(std::string *output)> &work, std::string *output,
                double *peak_mib) {
  output->clear();
  *peak_mib = -1;
  int fds[2];
  if (pipe(fds) != 0) {
    *output = "cannot create a pipe";
    return false;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    *output = "cannot fork";
    return false;
  }
  if (pid == 0) {
    close(fds[0]);
    std::string result;
    const bool ok = work(&result);
    // A status byte, then the output; _exit: no destructors, no atexit handlers of the parent's.
    result.insert(result.begin(), ok ? '1' : '0');
    for (size_t done = 0; done < result.size();) {
      const ssize_t n = write(fds[1], result.data() + done, result.size() - done);
      if (n <= 0) _exit(2);
      done += static_cast<size_t>(n);
    }
    _exit(0);
  }
  close(fds[1]);
  // Read to the end before waiting: the output (an encoded model) may exceed the pipe buffer.
  std::string received;
  char buf[65536];
  for (ssize_t n; (n = read(fds[0], buf, sizeof(buf))) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    received.append(buf, static_cast<size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  struct rusage usage;
  if (wait4(pid, &status, 0, &usage) != pid) {
    *output = "cannot wait for the child process";
    return false;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || received.empty()) {
    *output = WIFSIGNALED(status)
                  ? "child process killed by signal " + std::to_string(WTERMSIG(status))
                  : "child process failed";
    return false;
  }
  *peak_mib = usage.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
  output->assign(received, 1, std::string::npos);
  return received[0] == '1';
}

int RunScaling(const ScalingOptions &o) {
  const std::vector<ScalingCodec> codecs = BuildCodecs(o);
  std::printf("hfdraco_bench -scaling: bumpy sphere (hfdraco_make_surface) of");
  for (double m : o.millions) std::printf(" %ld", static_cast<long>(std::llround(m * 1e6)));
  std::printf(" points; one run each%s\n",
              o.measure_memory ? ", in a child process per encode and per decode" : "");
  if (o.measure_memory) {
    hf::ReleaseFreeHeap();
    std::string unused;
    double idle = -1;
    RunInChild([](std::string *) { return true; }, &unused, &idle);
    // What every peak below includes before any work: this process as forked.
    std::printf("peak memory: a child that codes nothing peaks at %.1f MiB\n", idle);
  }
  std::printf("ratio: encode time per point / that at the smallest size (same codec)\n\n%s",
              FormatHeader().c_str());
  std::fflush(stdout);

  // Runs `work` in a child when measuring memory (peak into *peak_mib), else in this process.
  auto run = [&](const std::function<bool(std::string *)> &work, std::string *output,
                 double *peak_mib) {
    if (o.measure_memory) return RunInChild(work, output, peak_mib);
    return work(output);
  };
  // Outputs: wall and CPU seconds, then the encoded file or the decoded point count.
  constexpr size_t kTimes = 2 * sizeof(double);
  auto pack = [](const double times[2], const char *data, size_t size, std::string *out) {
    out->assign(reinterpret_cast<const char *>(times), kTimes);
    out->append(data, size);
  };
  auto time_of = [](const std::string &output, int i) {
    double times[2] = {0, 0};
    if (output.size() >= kTimes) std::memcpy(times, output.data(), kTimes);
    return times[i];
  };

  std::vector<ScalingRow> rows;
  std::vector<double> smallest_us(codecs.size(), 0.0);
  int failures = 0;
  for (double m : o.millions) {
    const long n = static_cast<long>(std::llround(m * 1e6));
    std::unique_ptr<draco::PointCloud> pc = hftools::MakeBumpySphere(n);
    std::vector<ScalingRow> size_rows(codecs.size());
    std::vector<std::string> encoded(codecs.size()), errors(codecs.size());
    std::vector<bool> ok(codecs.size(), false);
    for (size_t c = 0; c < codecs.size(); ++c) {
      ScalingRow &row = size_rows[c];
      row.codec = codecs[c].codec;
      row.params = codecs[c].params;
      row.points = n;
      hf::ReleaseFreeHeap();  // the parent holds the input (and the smaller sizes' rows) only
      std::string output;
      ok[c] = run(
          [&](std::string *out) {
            draco::EncoderBuffer buffer;
            const double t0 = NowSeconds(), c0 = CpuSeconds();
            const draco::Status status = codecs[c].encode(*pc, &buffer);
            const double times[2] = {NowSeconds() - t0, CpuSeconds() - c0};
            if (!status.ok()) {
              *out = status.error_msg_string();
              return false;
            }
            pack(times, buffer.data(), buffer.size(), out);
            return true;
          },
          &output, &row.encode_peak_mib);
      if (!ok[c]) {
        errors[c] = output;
        continue;
      }
      row.encode_s = time_of(output, 0);
      row.encode_cpu_s = time_of(output, 1);
      encoded[c] = output.substr(kTimes);
    }
    pc.reset();  // decoding does not need the input: keep it out of the decoder's peak
    for (size_t c = 0; c < codecs.size(); ++c) {
      ScalingRow &row = size_rows[c];
      if (!ok[c]) {
        std::printf("%-12s %-12s %9ld FAILED: %s\n", row.codec.c_str(), row.params.c_str(), n,
                    errors[c].c_str());
        ++failures;
        continue;
      }
      row.bytes = encoded[c].size();
      row.bpp = 8.0 * static_cast<double>(row.bytes) / static_cast<double>(n);
      hf::ReleaseFreeHeap();
      std::string output;
      const bool decoded = run(
          [&](std::string *out) {
            draco::DecoderBuffer in;
            in.Init(encoded[c].data(), encoded[c].size());
            const double t0 = NowSeconds(), c0 = CpuSeconds();
            auto maybe = hfdraco::DecodeGeometry(&in);
            const double times[2] = {NowSeconds() - t0, CpuSeconds() - c0};
            if (!maybe.ok()) {
              *out = maybe.status().error_msg_string();
              return false;
            }
            const uint64_t points = maybe.value()->num_points();
            pack(times, reinterpret_cast<const char *>(&points), sizeof(points), out);
            return true;
          },
          &output, &row.decode_peak_mib);
      if (!decoded || output.size() != kTimes + sizeof(uint64_t)) {
        std::printf("%-12s %-12s %9ld FAILED (decode): %s\n", row.codec.c_str(),
                    row.params.c_str(), n, output.c_str());
        ++failures;
        continue;
      }
      row.decode_s = time_of(output, 0);
      uint64_t points_out = 0;
      std::memcpy(&points_out, output.data() + kTimes, sizeof(points_out));
      row.points_out = static_cast<size_t>(points_out);
      if (smallest_us[c] <= 0) smallest_us[c] = row.EncodeUsPerPoint();
      row.time_ratio = smallest_us[c] > 0 ? row.EncodeUsPerPoint() / smallest_us[c] : 0;
      std::printf("%s\n", FormatRow(row).c_str());
      std::fflush(stdout);
      rows.push_back(row);
    }
  }
  if (!o.csv_path.empty() && !WriteScalingCsv(o.csv_path, rows)) {
    std::fprintf(stderr, "Error: cannot write %s\n", o.csv_path.c_str());
    return 1;
  }
  if (!o.svg_path.empty() && !WriteScalingSvg(o.svg_path, rows)) {
    std::fprintf(stderr, "Error: cannot write %s\n", o.svg_path.c_str());
    return 1;
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace hfbench
