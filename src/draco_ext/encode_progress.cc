#include "draco_ext/encode_progress.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

namespace hfdraco {
namespace {

// Each stage the encoder reports, the share of a candidate's time done when it ends, and the
// stage that runs next (what the user is shown). Shares from bunny at 2 bits per point, scale 1
// (3.1 s a candidate: geometry 34 %, of it resampling 22 %; embedded streams 11 %; rate
// trials, point layer and wavelet levels 42 %; measuring the candidate 13 %).
struct StageShare {
  const char *done;
  double end;
  const char *next;
};
constexpr StageShare kStages[] = {
    {"mls", 0.013, "neighbours"},
    {"neighbours", 0.026, "normals"},
    {"normals", 0.029, "orientation"},
    {"orientation", 0.052, "partition"},
    {"partition", 0.087, "parameterization"},
    {"parameterization", 0.106, "resampling"},
    {"resampling", 0.329, "gap filling"},
    {"gap filling", 0.342, "coding"},
    {"coding", 0.452, "rate trials"},
    {"trials", 0.87, "finishing"},
};
constexpr double kMeasuringStart = 0.87;
// The grid search's last step (the winner's other figure) after the last candidate.
constexpr double kCandidatesEnd = 0.98;

}  // namespace

EncodeProgressTracker::EncodeProgressTracker(Callback callback, int expected_candidates,
                                             bool open_ended)
    : callback_(std::move(callback)),
      expected_(std::max(1, expected_candidates)),
      open_ended_(open_ended) {}

double EncodeProgressTracker::CandidateStart(int k) const {
  // Equal shares; open-ended, from the expected count less one each candidate takes half of
  // what is left, so that an extra candidate never reaches the end.
  const double share = kCandidatesEnd / expected_;
  if (!open_ended_) return std::min(k, expected_) * share;
  if (k < expected_ - 1) return k * share;
  return kCandidatesEnd - share * std::pow(0.5, k - (expected_ - 1));
}

void EncodeProgressTracker::Report(const std::string &stage, double within_candidate) {
  stage_ = stage;
  const int k = std::max(0, candidate_);
  const double begin = CandidateStart(k), end = CandidateStart(k + 1);
  const double fraction = begin + (end - begin) * std::min(1.0, std::max(0.0, within_candidate));
  last_ = std::max(last_, std::min(fraction, kCandidatesEnd));
  EncodeProgress p;
  p.stage = stage;
  p.fraction = last_;
  p.candidate = k + 1;
  p.candidates = std::max(expected_, k + 1);
  p.sampling_scale = scale_;
  callback_(p);
}

void EncodeProgressTracker::BeginCandidate(double sampling_scale) {
  if (!enabled()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  scale_ = sampling_scale;
  if (candidate_ < 0 && !stage_.empty()) {
    // Stages that serve every candidate ran before the first began: they count as its own.
    candidate_ = 0;
    awaiting_first_stage_ = true;
    const std::string current = stage_;
    Report(current, 0.0);
    return;
  }
  ++candidate_;
  awaiting_first_stage_ = true;
  // What the last candidate began with (stages shared by all run only once).
  Report(first_stage_.empty() ? "mls" : first_stage_, 0.0);
}

void EncodeProgressTracker::StageDone(const std::string &stage) {
  if (!enabled()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  if (awaiting_first_stage_ && candidate_ >= 0) first_stage_ = stage;
  awaiting_first_stage_ = false;
  for (const StageShare &s : kStages) {
    if (stage == s.done) {
      Report(s.next, s.end);
      return;
    }
  }
  Report(stage, 0.0);  // unknown: the fraction holds (Report never lowers it)
}

void EncodeProgressTracker::Measuring() {
  if (!enabled()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  Report("measuring", kMeasuringStart);
}

void EncodeProgressTracker::Finish() {
  if (!enabled()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  last_ = 1.0;
  EncodeProgress p;
  p.stage = "done";
  p.fraction = 1.0;
  p.candidate = std::max(1, candidate_ + 1);
  p.candidates = p.candidate;
  p.sampling_scale = scale_;
  callback_(p);
}

}  // namespace hfdraco
