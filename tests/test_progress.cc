// Progress (issue 12): the tools' progress printer (tools/progress_line.h) with an injected
// clock, the fractions EncodeHeightField reports, and that reporting them changes no byte.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "draco_ext/encode_progress.h"
#include "hfdraco/hfdraco.h"
#include "progress_line.h"
#include "util/draco_fixtures.h"
#include "util/surfaces.h"
#include "util/test_env.h"

namespace {

// A ProgressLine writing into memory, on a clock the test moves.
class CapturedProgress {
 public:
  explicit CapturedProgress(int terminal) {
    stream_ = open_memstream(&data_, &size_);
    hftools::ProgressLine::Options o;
    o.stream = stream_;
    o.terminal = terminal;
    o.delay = 1.0;
    o.clock = [this] { return now_; };
    line_ = std::make_unique<hftools::ProgressLine>("job", o);
  }
  ~CapturedProgress() {
    line_.reset();
    std::fclose(stream_);
    std::free(data_);
  }
  hftools::ProgressLine &line() { return *line_; }
  void Advance(double seconds) { now_ += seconds; }
  std::string Text() {
    std::fflush(stream_);
    return std::string(data_, size_);
  }
  std::vector<std::string> Lines() {
    std::vector<std::string> lines;
    const std::string text = Text();
    size_t begin = 0;
    for (size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1)
      lines.push_back(text.substr(begin, end - begin));
    EXPECT_EQ(begin, text.size()) << "plain output ends with a newline";
    return lines;
  }

 private:
  FILE *stream_ = nullptr;
  char *data_ = nullptr;
  size_t size_ = 0;
  double now_ = 100.0;
  std::unique_ptr<hftools::ProgressLine> line_;
};

int PercentOf(const std::string &line) {
  const size_t pct = line.find('%');
  if (pct == std::string::npos) return -1;
  size_t begin = pct;
  while (begin > 0 && line[begin - 1] >= '0' && line[begin - 1] <= '9') --begin;
  return std::atoi(line.substr(begin, pct - begin).c_str());
}

TEST(ProgressLine, ShortJobPrintsNothing) {
  CapturedProgress p(0);
  for (int i = 0; i <= 10; ++i) {
    p.line().Update("stage", i / 10.0);
    p.Advance(0.09);  // 0.99 s in all
  }
  p.line().Finish();
  EXPECT_EQ(p.Text(), "");
}

TEST(ProgressLine, PlainLinesAreFewMonotoneAndEndAtHundred) {
  CapturedProgress p(0);
  // 1000 updates over 20 s, the fraction jittering downwards now and then.
  for (int i = 0; i < 1000; ++i) {
    const double f = (i % 7 == 3 ? i - 5 : i) / 1000.0;
    p.line().Update(i < 500 ? "first" : "second", f);
    p.Advance(0.02);
  }
  p.line().Finish();
  const std::vector<std::string> lines = p.Lines();
  ASSERT_GE(lines.size(), 3u);
  EXPECT_LE(lines.size(), 14u) << p.Text();  // a line per 10 % (or 10 s), and the last
  int previous = -1;
  for (const std::string &line : lines) {
    EXPECT_EQ(line.find('\r'), std::string::npos);
    EXPECT_EQ(line.rfind("job: ", 0), 0u) << line;
    const int percent = PercentOf(line);
    EXPECT_GE(percent, previous) << p.Text();
    previous = percent;
  }
  EXPECT_EQ(PercentOf(lines.front()), 5);  // first line once 1 s has passed (at 5 %)
  EXPECT_NE(lines.back().find("100%"), std::string::npos) << lines.back();
  EXPECT_NE(lines.back().find("20.0 s"), std::string::npos) << lines.back();
  for (size_t i = 0; i + 1 < lines.size(); ++i)
    EXPECT_EQ(lines[i].find("100%"), std::string::npos) << "100 % only at the end";
}

TEST(ProgressLine, PlainHundredPercentOnce) {
  CapturedProgress p(0);
  p.Advance(3.0);
  p.line().Update("work", 0.5);
  p.line().Update("done", 1.0);
  p.line().Finish();
  const std::vector<std::string> lines = p.Lines();
  ASSERT_EQ(lines.size(), 2u) << p.Text();
  EXPECT_EQ(lines[1], "job: done  100%  3.0 s");
}

TEST(ProgressLine, PlainLinesAlsoEveryFewSecondsWhenSlow) {
  CapturedProgress p(0);
  for (int i = 0; i < 60; ++i) {  // 1 % a second: a line per 10 s, not per 10 %
    p.line().Update("slow", i / 1000.0);
    p.Advance(1.0);
  }
  const std::vector<std::string> lines = p.Lines();
  EXPECT_GE(lines.size(), 5u);
  EXPECT_LE(lines.size(), 7u) << p.Text();
}

TEST(ProgressLine, TerminalRewritesOneLineAndEndsWithNewline) {
  CapturedProgress p(1);
  p.Advance(2.0);
  p.line().Update("a long stage name", 0.25);
  p.line().Message("a log line");
  p.Advance(0.5);
  p.line().Update("short", 0.5);
  p.line().Finish();
  const std::string text = p.Text();
  EXPECT_NE(text.find("\rjob: a long stage name   25%  2.0 s"), std::string::npos) << text;
  // The message is on a line of its own and the progress line is drawn again below it.
  EXPECT_NE(text.find("\ra log line\n\rjob: a long stage name"), std::string::npos) << text;
  EXPECT_NE(text.find("\rjob: short   50%  2.5 s"), std::string::npos) << text;
  EXPECT_NE(text.find("job: done  100%  2.5 s"), std::string::npos) << text;
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  // One newline for the message, one at the end: the progress itself stays on one line.
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2) << text;
}

TEST(ProgressLine, LongTerminalLinesKeepPercentAndTime) {
  CapturedProgress p(1);  // not a real terminal: 80 columns
  p.Advance(1.5);
  p.line().Update(std::string(100, 'a') + " the stage", 0.42);
  p.line().Restart(std::string(60, 'b') + " the job");
  p.Advance(1.5);
  p.line().Update("stage two", 0.5);
  const std::string text = p.Text();
  const size_t second = text.find("\r", 1);
  ASSERT_NE(second, std::string::npos) << text;
  EXPECT_LE(text.find('\r', second + 1) - second, 80u) << text;
  // A stage too long on its own loses its middle; a long label its start.
  EXPECT_NE(text.find("\raaa"), std::string::npos) << text;
  EXPECT_NE(text.find("...aaa"), std::string::npos) << text;
  EXPECT_NE(text.find("the stage   42%  1.5 s"), std::string::npos) << text;
  EXPECT_NE(text.find("\r...bbb"), std::string::npos) << text;
  EXPECT_NE(text.find("b the job: stage two   50%  1.5 s"), std::string::npos) << text;
}

TEST(ProgressLine, RestartClearsTheTerminalLineAndWaitsAgain) {
  CapturedProgress p(1);
  p.Advance(1.5);
  p.line().Update("x", 0.5);
  p.line().Restart("next");
  const std::string cleared = p.Text();
  ASSERT_FALSE(cleared.empty());
  EXPECT_EQ(cleared.back(), '\r');  // blanked and back at the start of the line
  p.Advance(0.5);
  p.line().Update("y", 0.9);  // 0.5 s into the new job: not shown yet
  p.line().Finish();
  EXPECT_EQ(p.Text(), cleared);
}

// Fractions an encode reports, in order.
struct Recorded {
  std::vector<hfdraco::EncodeProgress> calls;
  std::function<void(const hfdraco::EncodeProgress &)> Callback() {
    return [this](const hfdraco::EncodeProgress &p) { calls.push_back(p); };
  }
};

void ExpectMonotoneEndingAtOne(const Recorded &r) {
  ASSERT_GE(r.calls.size(), 2u);
  double previous = 0.0;
  for (size_t i = 0; i < r.calls.size(); ++i) {
    const hfdraco::EncodeProgress &p = r.calls[i];
    EXPECT_GE(p.fraction, previous) << "call " << i << " (" << p.stage << ")";
    EXPECT_LE(p.fraction, 1.0);
    if (i + 1 < r.calls.size()) {
      EXPECT_LT(p.fraction, 1.0) << "1 only in the last call";
    }
    previous = p.fraction;
  }
  EXPECT_EQ(r.calls.back().fraction, 1.0);
  EXPECT_EQ(r.calls.back().stage, "done");
}

TEST(EncodeProgressTracker, ExtraCandidatesAndSharedStagesStayMonotone) {
  Recorded r;
  hfdraco::EncodeProgressTracker t(r.Callback(), 2, /*open_ended=*/true);
  for (const char *s : {"mls", "neighbours", "normals", "orientation"}) t.StageDone(s);  // shared
  for (int k = 0; k < 6; ++k) {  // three more candidates than expected
    t.BeginCandidate(1.0 / (k + 1));
    for (const char *s : {"partition", "parameterization", "resampling", "gap filling",
                          "something new", "coding", "trials"})
      t.StageDone(s);
    t.Measuring();
  }
  t.Finish();
  t.Finish();  // once only
  t.StageDone("mls");
  ExpectMonotoneEndingAtOne(r);
  EXPECT_EQ(r.calls[1].stage, "normals");  // what runs after "neighbours"
  EXPECT_EQ(r.calls[4].candidate, 1);      // the shared stages belong to the first candidate
  EXPECT_EQ(r.calls[4].stage, "partition");
  EXPECT_EQ(r.calls[13].candidate, 2);  // 7 stages and the measuring later
  EXPECT_EQ(r.calls[13].stage, "partition") << "later candidates begin where the first did";
  EXPECT_EQ(r.calls[r.calls.size() - 2].candidate, 6);
  EXPECT_EQ(r.calls[r.calls.size() - 2].candidates, 6);
  EXPECT_LT(r.calls[r.calls.size() - 2].fraction, 0.99);
}

std::unique_ptr<draco::PointCloud> SmallTerrain() {
  // About 2,500 points: encodes in well under a second.
  const hftest::SampledSurface terrain = hftest::SampleTerrain(1.0, 0.02, 0.05, 9.0);
  return hftest::MakeDracoPointCloud(terrain.points, {});
}

std::string EncodeBytes(const draco::PointCloud &pc, const hfdraco::HeightFieldEncoderOptions &o) {
  draco::EncoderBuffer buffer;
  const draco::Status status = hfdraco::EncodeHeightField(pc, o, &buffer);
  EXPECT_TRUE(status.ok()) << status.error_msg_string();
  return std::string(buffer.data(), buffer.size());
}

TEST(EncodeProgress, GridSearchReportsMonotoneFractionsAndTheSameBytes) {
  const auto cloud = SmallTerrain();
  hfdraco::HeightFieldEncoderOptions options;
  options.bits_per_point = 4.0;
  options.threads = 1;
  const std::string plain = EncodeBytes(*cloud, options);
  Recorded r;
  options.progress = r.Callback();
  const std::string with_progress = EncodeBytes(*cloud, options);
  EXPECT_EQ(plain, with_progress) << "progress must not change the encoded bytes";
  ExpectMonotoneEndingAtOne(r);
  // Several candidates, each through the geometry stages.
  EXPECT_GE(r.calls[r.calls.size() - 2].candidate, 2);
  bool resampling = false, measuring = false;
  for (const hfdraco::EncodeProgress &p : r.calls) {
    resampling |= p.stage == "resampling";
    measuring |= p.stage == "measuring";
  }
  EXPECT_TRUE(resampling && measuring);
  EXPECT_GT(r.calls.back().sampling_scale, 0.0);
}

TEST(EncodeProgress, SingleEncodeReportsMonotoneFractionsAndTheSameBytes) {
  const auto cloud = SmallTerrain();
  hfdraco::HeightFieldEncoderOptions options;
  options.sampling_scale = 1.0;
  options.threads = 1;
  const std::string plain = EncodeBytes(*cloud, options);
  Recorded r;
  options.progress = r.Callback();
  EXPECT_EQ(plain, EncodeBytes(*cloud, options));
  ExpectMonotoneEndingAtOne(r);
  for (const hfdraco::EncodeProgress &p : r.calls) EXPECT_EQ(p.candidates, 1);
  // Past the geometry stages before the end (the fraction is spread over the encode).
  EXPECT_GT(r.calls[r.calls.size() - 2].fraction, 0.5);
}

TEST(EncodeProgress, NoFinalCallAfterAnError) {
  hfdraco::HeightFieldEncoderOptions options;
  options.bits_per_point = -1.0;
  Recorded r;
  options.progress = r.Callback();
  draco::EncoderBuffer buffer;
  EXPECT_FALSE(hfdraco::EncodeHeightField(*SmallTerrain(), options, &buffer).ok());
  for (const hfdraco::EncodeProgress &p : r.calls) EXPECT_LT(p.fraction, 1.0);
}

// The tools: progress on stderr without -quiet (shown at once with HFDRACO_PROGRESS_DELAY=0;
// stderr is a file here, so plain lines), none with it.
class ProgressTools : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = hftest::TempDir(std::string("progress_tools_") +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    input_ = dir_ + "/terrain.ply";
    ASSERT_TRUE(hftest::WriteWithDraco(*SmallTerrain(), input_));
  }
  // Runs `args` with stdout to /dev/null; returns stderr.
  std::string Stderr(const std::string &args, int *exit_code) {
    const std::string err = dir_ + "/stderr.txt";
    // Braces: RunCommand's own 2>&1 then applies to the group, not to the tool.
    *exit_code =
        hftest::RunCommand("{ HFDRACO_PROGRESS_DELAY=0 " + args + " >/dev/null 2>" + err + "; }")
            .exit_code;
    return hftest::ReadFileBytes(err);
  }
  std::string dir_, input_;
};

TEST_F(ProgressTools, EncoderShowsProgressUnlessQuiet) {
  const std::string cmd = hftest::ToolPath("hfdraco_encoder") + " -i " + input_ + " -o " + dir_ +
                          "/t.drc -method heightfield -bpp 2";
  int code = -1;
  const std::string shown = Stderr(cmd, &code);
  ASSERT_EQ(code, 0) << shown;
  EXPECT_NE(shown.find("hfdraco_encoder: "), std::string::npos) << shown;
  EXPECT_NE(shown.find("resampling"), std::string::npos) << shown;
  EXPECT_NE(shown.find("done  100%"), std::string::npos) << shown;
  EXPECT_EQ(shown.find('\r'), std::string::npos) << "no terminal: plain lines";
  const std::string quiet = Stderr(cmd + " -quiet", &code);
  ASSERT_EQ(code, 0) << quiet;
  EXPECT_EQ(quiet, "");
}

TEST_F(ProgressTools, GltfShowsProgressUnlessQuiet) {
  const std::string cmd = hftest::ToolPath("hfdraco_gltf") + " compress " + input_ + " " + dir_ +
                          "/t.glb -bpp 2";
  int code = -1;
  const std::string shown = Stderr(cmd, &code);
  ASSERT_EQ(code, 0) << shown;
  EXPECT_NE(shown.find("hfdraco_gltf: "), std::string::npos) << shown;
  EXPECT_NE(shown.find("done  100%"), std::string::npos) << shown;
  const std::string quiet = Stderr(cmd + " -quiet", &code);
  ASSERT_EQ(code, 0) << quiet;
  EXPECT_EQ(quiet.find('%'), std::string::npos) << quiet;
}

TEST_F(ProgressTools, BenchPrintsALinePerConfigurationUnlessQuiet) {
  const std::string cmd = hftest::ToolPath("hfdraco_bench") + " -i " + input_ +
                          " -codecs kd_tree,heightfield -qp 10:11 -bpp 2 -runs 1";
  int code = -1;
  const std::string shown = Stderr(cmd, &code);
  ASSERT_EQ(code, 0) << shown;
  // Memory pass and timed pass, each a line per configuration as it finishes.
  for (const char *row : {"hfdraco_bench: memory [1/3] kd_tree qp=10 cl=7: peak ",
                          "hfdraco_bench: memory [3/3] heightfield bpp=2: peak ",
                          "hfdraco_bench: [1/3] kd_tree qp=10 cl=7: ",
                          "hfdraco_bench: [2/3] kd_tree qp=11 cl=7: ",
                          "hfdraco_bench: [3/3] heightfield bpp=2: "})
    EXPECT_NE(shown.find(row), std::string::npos) << row << "\n" << shown;
  EXPECT_NE(shown.find(" bpp, E_rms "), std::string::npos) << shown;
  // The height-field encode's progress (from the child process in the memory pass, too).
  EXPECT_NE(shown.find("hfdraco_bench: memory [3/3] heightfield bpp=2: scale "),
            std::string::npos) << shown;
  EXPECT_NE(shown.find("hfdraco_bench: [3/3] heightfield bpp=2: scale "), std::string::npos)
      << shown;
  const std::string quiet = Stderr(cmd + " -quiet", &code);
  ASSERT_EQ(code, 0) << quiet;
  EXPECT_EQ(quiet, "");
}

}  // namespace
