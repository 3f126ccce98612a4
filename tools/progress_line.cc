#include "progress_line.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace hftools {
namespace {

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Columns of the terminal on `stream`, 80 when unknown: a longer line would wrap, and \r
// would then rewrite only its last row.
size_t TerminalColumns(FILE *stream) {
  struct winsize size {};
  if (ioctl(fileno(stream), TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  return 80;
}

}  // namespace

ProgressLine::ProgressLine(std::string label) : ProgressLine(std::move(label), Options()) {}

ProgressLine::ProgressLine(std::string label, Options options)
    : label_(std::move(label)), options_(std::move(options)) {
  if (options_.stream == nullptr) options_.stream = stderr;
  terminal_ = options_.terminal < 0 ? isatty(fileno(options_.stream)) != 0 : options_.terminal != 0;
  if (options_.delay < 0) {
    options_.delay = 1.0;
    const char *env = std::getenv("HFDRACO_PROGRESS_DELAY");
    char *end = nullptr;
    const double d = env ? std::strtod(env, &end) : -1.0;
    if (env && end != env && *end == '\0' && d >= 0) options_.delay = d;
  }
  start_ = Now();
}

ProgressLine::~ProgressLine() { Clear(); }

double ProgressLine::Now() const { return options_.clock ? options_.clock() : SteadySeconds(); }

double ProgressLine::Elapsed() const { return Now() - start_; }

void ProgressLine::Update(const std::string &stage, double fraction) {
  if (finished_) return;
  if (!(fraction >= 0.0)) fraction = 0.0;  // NaN too
  fraction_ = std::max(fraction_, std::min(1.0, fraction));
  stage_ = stage;
  const double now = Now();
  if (now - start_ < options_.delay) return;
  bool draw;
  if (terminal_) {
    draw = !on_screen_ || stage_ != last_stage_ || now - last_draw_ >= options_.redraw_interval;
  } else {
    draw = !shown_ || fraction_ - last_fraction_ >= options_.plain_step - 1e-12 ||
           now - last_draw_ >= options_.plain_interval;
  }
  if (draw) Draw(false);
}

void ProgressLine::Message(const std::string &line) {
  const bool redraw = on_screen_;
  Clear();
  std::fprintf(options_.stream, "%s\n", line.c_str());
  if (redraw) Draw(false);
  std::fflush(options_.stream);
}

void ProgressLine::Finish() {
  if (finished_) return;
  finished_ = true;
  if (!shown_) return;  // nothing shown (a short job): nothing to end
  if (!terminal_ && last_fraction_ >= 1.0) return;  // the last line said 100 % already
  fraction_ = 1.0;
  stage_ = "done";
  Draw(true);
}

void ProgressLine::Restart(const std::string &label) {
  Clear();
  if (!label.empty()) label_ = label;
  start_ = Now();
  stage_.clear();
  last_stage_.clear();
  fraction_ = 0.0;
  last_fraction_ = -1.0;
  last_draw_ = -1e300;
  shown_ = false;
  finished_ = false;
}

void ProgressLine::Draw(bool final_line) {
  const double now = Now();
  // Whole percents, rounded down: 100 % only once the job is done.
  const int percent = static_cast<int>(std::floor(fraction_ * 100.0 + 1e-9));
  char tail[64];
  std::snprintf(tail, sizeof(tail), "%3d%%  %.1f s", percent, std::max(0.0, now - start_));
  std::string label = label_, stage = stage_;
  if (terminal_) {
    // Too long for the terminal: the label loses its start first (its end names the job),
    // then the stage its middle; percent and time always stay visible.
    const size_t columns = TerminalColumns(options_.stream);
    const size_t room = columns > std::strlen(tail) + 3 ? columns - std::strlen(tail) - 3 : 0;
    const size_t stage_room = stage.size() + (stage.empty() ? 0 : 2);
    if (label.size() + stage_room > room) {
      if (room >= stage_room + 12) {
        const size_t keep = room - stage_room - 3;
        label = "..." + label.substr(label.size() - keep);
      } else {
        label.clear();
        if (stage.size() > room) {
          const size_t keep = room > 3 ? room - 3 : 0, first = keep / 2;
          stage = keep == 0 ? "" : stage.substr(0, first) + "..." +
                                       stage.substr(stage.size() - (keep - first));
        }
      }
    }
  }
  std::string head = label;
  if (!stage.empty()) head += (head.empty() ? "" : ": ") + stage;
  std::string text = head + (head.empty() ? "" : "  ") + tail;
  if (terminal_) {
    // Spaces over what is left of a longer previous line.
    const size_t pad = drawn_width_ > text.size() ? drawn_width_ - text.size() : 0;
    std::fprintf(options_.stream, "\r%s%*s%s", text.c_str(), static_cast<int>(pad), "",
                 final_line ? "\n" : "");
    if (pad > 0 && !final_line) std::fprintf(options_.stream, "\r%s", text.c_str());
    on_screen_ = !final_line;
    drawn_width_ = final_line ? 0 : text.size();
  } else {
    std::fprintf(options_.stream, "%s\n", text.c_str());
  }
  std::fflush(options_.stream);
  shown_ = true;
  last_draw_ = now;
  last_fraction_ = fraction_;
  last_stage_ = stage_;
}

void ProgressLine::Clear() {
  if (!on_screen_) return;
  std::fprintf(options_.stream, "\r%*s\r", static_cast<int>(drawn_width_), "");
  std::fflush(options_.stream);
  on_screen_ = false;
  drawn_width_ = 0;
}

std::string DescribeEncodeStage(const hfdraco::EncodeProgress &p) {
  if (p.candidates <= 1 || p.stage == "done") return p.stage;
  char head[64];
  if (p.sampling_scale > 0) {
    std::snprintf(head, sizeof(head), "scale %.3g (%d of ~%d): ", p.sampling_scale, p.candidate,
                  p.candidates);
  } else {  // stages shared by the candidates, before the first scale is chosen
    std::snprintf(head, sizeof(head), "(%d of ~%d): ", p.candidate, p.candidates);
  }
  return head + p.stage;
}

}  // namespace hftools
