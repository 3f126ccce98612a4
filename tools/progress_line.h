// Progress of a long job on stderr, for the command-line tools: on a terminal one line rewritten
// in place ("label: stage  42%  12.3 s"), ended with a newline when the job finishes; in a log
// (not a terminal) plain lines, at most one per `plain_step` of progress or `plain_interval`
// seconds, so that logs stay short. A job that ends within `delay` seconds prints nothing.
#ifndef TOOLS_PROGRESS_LINE_H_
#define TOOLS_PROGRESS_LINE_H_

#include <cstdio>
#include <functional>
#include <string>

#include "hfdraco/hfdraco.h"

namespace hftools {

class ProgressLine {
 public:
  struct Options {
    FILE *stream = stderr;
    // -1: ask isatty(fileno(stream)); 0 / 1: plain lines / one rewritten line.
    int terminal = -1;
    // Seconds before anything is shown; < 0: $HFDRACO_PROGRESS_DELAY if set (tests set 0 to
    // see the progress of short jobs), else 1.
    double delay = -1.0;
    double plain_step = 0.10;      // plain lines: a line per this much progress...
    double plain_interval = 10.0;  // ... or per this many seconds, whichever comes first
    double redraw_interval = 0.1;  // terminal: at most this often (stage changes redraw too)
    // Seconds from any fixed origin; empty: std::chrono::steady_clock. Tests inject a clock.
    std::function<double()> clock;
  };

  // `label` starts every line (e.g. the tool's name).
  explicit ProgressLine(std::string label);
  ProgressLine(std::string label, Options options);
  ~ProgressLine();  // clears a line left on the terminal (the job did not finish)
  ProgressLine(const ProgressLine &) = delete;
  ProgressLine &operator=(const ProgressLine &) = delete;

  // Progress of the job: `fraction` in [0, 1] (clamped; a lower value than before shows the
  // previous one: the line never goes backwards) and what runs now.
  void Update(const std::string &stage, double fraction);
  // A message line of its own (e.g. a log line), printed now; on a terminal the progress line
  // is cleared first and drawn again below it.
  void Message(const std::string &line);
  // The job is done: if progress was shown, a last line at 100 % (terminal: newline).
  void Finish();
  // A new job on the same line: fraction, elapsed time and the delay start again; `label`
  // replaces the label if not empty. A line on the terminal is cleared first.
  void Restart(const std::string &label = "");
  // Takes the line off the terminal (before other output); the next Update draws it again.
  void Clear();

  // Whether this prints to a terminal (one rewritten line).
  bool terminal() const { return terminal_; }
  double Elapsed() const;

 private:
  double Now() const;
  void Draw(bool final_line);

  std::string label_;
  Options options_;
  bool terminal_ = false;
  double start_ = 0.0;
  std::string stage_;
  double fraction_ = 0.0;
  bool shown_ = false;          // something of this job was printed
  bool on_screen_ = false;      // terminal: the line is displayed and not ended
  size_t drawn_width_ = 0;      // terminal: characters of the displayed line
  double last_draw_ = -1e300;   // time of the last line
  double last_fraction_ = -1.0;  // fraction of the last plain line
  std::string last_stage_;
  bool finished_ = false;
};

// The stage of a height-field encode for ProgressLine::Update: "resampling", or with a
// grid-density search "scale 0.7 (2 of ~4): resampling" (no scale yet: "(1 of ~4): normals").
std::string DescribeEncodeStage(const hfdraco::EncodeProgress &progress);

}  // namespace hftools

#endif  // TOOLS_PROGRESS_LINE_H_
