// Turns the events of one EncodeHeightField call (grid-density candidates begun, geometry
// stages finished, coding, measuring) into HeightFieldEncoderOptions::progress calls with a
// fraction of the whole encode that never decreases and is 1 exactly once, at Finish().
//
// The fraction is an estimate from the events alone (no clocks), so the same encode reports the
// same fractions: candidate k of an expected count spans an equal share (candidates past the
// expected count take half of what is left each), and a stage within a candidate its typical
// share of a candidate's time (measured on bunny and dragon). Stages may be skipped (cached)
// or repeated; the fraction then jumps or holds, never goes back.
#ifndef HFDRACO_DRACO_EXT_ENCODE_PROGRESS_H_
#define HFDRACO_DRACO_EXT_ENCODE_PROGRESS_H_

#include <functional>
#include <mutex>
#include <string>

#include "hfdraco/hfdraco.h"

namespace hfdraco {

class EncodeProgressTracker {
 public:
  using Callback = std::function<void(const EncodeProgress &)>;
  // `expected_candidates`: grid densities the encode will try (at least 1), the exact count
  // unless `open_ended` (a search that stops when the error rises: an estimate).
  EncodeProgressTracker(Callback callback, int expected_candidates, bool open_ended);

  bool enabled() const { return static_cast<bool>(callback_); }
  // A new grid-density candidate (its encode starts with the geometry stages). Stages reported
  // before the first candidate (an analysis shared by all) count as the first candidate's.
  void BeginCandidate(double sampling_scale);
  // `stage` finished: a geometry stage name (hf::StageTiming::stage) or one of "coding" (the
  // embedded streams are built), "trials" (cuts and trials done). Unknown names hold the
  // fraction and show the name.
  void StageDone(const std::string &stage);
  // The candidate's result is being measured (grid search only).
  void Measuring();
  // The encode is complete: fraction 1, stage "done". Later calls do nothing.
  void Finish();

  // Wraps `on_stage` (e.g. a hf::HeightFieldOptions::on_stage) so that it also reports the
  // stage here; keeps what it did before. Works with any callable taking an object with a
  // `stage` string member.
  template <typename StageCallback>
  void Attach(StageCallback *on_stage) {
    if (!enabled()) return;
    StageCallback previous = *on_stage;
    *on_stage = [this, previous](const auto &timing) {
      if (previous) previous(timing);
      StageDone(timing.stage);
    };
  }

 private:
  // Start of candidate k (0-based) as a fraction of the whole encode.
  double CandidateStart(int k) const;
  void Report(const std::string &stage, double within_candidate);

  Callback callback_;
  int expected_ = 1;
  bool open_ended_ = false;
  int candidate_ = -1;  // 0-based, -1 before the first
  double scale_ = 0.0;
  std::string stage_;  // the last one reported
  // The first stage a candidate finished after it began: the next one begins with it too.
  std::string first_stage_;
  bool awaiting_first_stage_ = false;
  double last_ = 0.0;
  bool finished_ = false;
  std::mutex mutex_;  // calls to the callback never overlap
};

}  // namespace hfdraco

#endif  // HFDRACO_DRACO_EXT_ENCODE_PROGRESS_H_
