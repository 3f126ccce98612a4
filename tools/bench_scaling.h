// hfdraco_bench -scaling: time and peak memory per point of the height-field method (and of
// Draco's kd-tree coder for reference) on generated surfaces of growing size, as a table, CSV
// and a log-log SVG plot. Issue 12: the cost per point must not grow with the model.
#ifndef TOOLS_BENCH_SCALING_H_
#define TOOLS_BENCH_SCALING_H_

#include <functional>
#include <string>
#include <vector>

namespace hfbench {

// Sizes of `hfdraco_bench -scaling default`, millions of points.
std::vector<double> DefaultScalingSizes();

// "0.25,1,4" (millions of points) or "default" into `millions`, sorted ascending without
// repeats; returns "" or an error message naming the bad item.
std::string ParseScalingSizes(const std::string &list, std::vector<double> *millions);

struct ScalingOptions {
  std::vector<double> millions;  // sizes, ascending
  double bits_per_point = 2.0;   // height-field rate
  // Grid density (resampled points per input point); 0 = chosen by the rate, which may pick
  // another density at each size: fixed, every size does the same work per point.
  double sampling_scale = 0.0;
  int threads = 0;               // height-field encoder threads (<= 0: all cores)
  int compression_level = 7;     // kd-tree reference (qp 11)
  int heightfield_level = 7;     // the height field's -cl (how much it searches)
  bool measure_memory = true;
  std::string csv_path, svg_path;
};

// Prints the table (and writes the CSV / SVG when asked); returns the process exit code.
int RunScaling(const ScalingOptions &options);

// Runs `work` in a forked child and hands back what it wrote to `*output` (through a pipe) and
// the child's peak resident memory in MiB (ru_maxrss from wait4). False if `work` returned
// false (`*output` is then its message) or the child could not run or died. The child starts
// with the caller's resident pages, which count in the peak: callers release what the figure
// should not include.
bool RunInChild(const std::function<bool(std::string *output)> &work, std::string *output,
                double *peak_mib);

}  // namespace hfbench

#endif  // TOOLS_BENCH_SCALING_H_
