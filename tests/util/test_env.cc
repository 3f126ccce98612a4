#include "util/test_env.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace hftest {

std::string ToolPath(const std::string &tool) { return std::string(HFDRACO_BIN_DIR) + "/" + tool; }

std::string TestDataPath(const std::string &name) {
  return std::string(HFDRACO_TESTDATA_DIR) + "/" + name;
}

std::string ModelPath(const std::string &name) {
  // HFDRACO_MODELS_DIR in the environment overrides the default; set empty, it skips the
  // real-model tests (the sanitized run does, see scripts/hardening.sh).
  const char *from_env = std::getenv("HFDRACO_MODELS_DIR");
  const std::string dir = from_env ? from_env : HFDRACO_MODELS_DIR;
  if (dir.empty()) return std::string();
  const std::string path = dir + "/" + name;
  return FileExists(path) ? path : std::string();
}

namespace {

// The folders TempDir made, removed when the test process exits (each test runs in its own
// process under ctest, so a folder per pid would otherwise pile up in /tmp). Set
// HFDRACO_KEEP_TEST_FILES to look at them after a failure.
class TempDirs {
 public:
  void Add(const std::string &dir) { dirs_.push_back(dir); }
  ~TempDirs() {
    if (getpid() != owner_ || std::getenv("HFDRACO_KEEP_TEST_FILES") != nullptr) return;
    for (const std::string &dir : dirs_) {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  }

 private:
  const pid_t owner_ = getpid();
  std::vector<std::string> dirs_;
};

TempDirs &MadeTempDirs() {
  static TempDirs dirs;
  return dirs;
}

}  // namespace

std::string TempDir(const std::string &tag) {
  namespace fs = std::filesystem;
  // The process id keeps concurrent test runs (several build trees, CI) apart.
  const fs::path dir =
      fs::temp_directory_path() / ("hfdraco_test_" + tag + "_" + std::to_string(getpid()));
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  MadeTempDirs().Add(dir.string());
  return dir.string();
}

CommandResult RunCommand(const std::string &command) {
  CommandResult result;
  FILE *pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return result;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) result.output.append(buf, n);
  const int status = pclose(pipe);
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.exit_code = 128 + WTERMSIG(status);
  }
  return result;
}

std::string ReadFileBytes(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteFileBytes(const std::string &path, const std::string &bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

bool FileExists(const std::string &path) { return std::filesystem::exists(path); }

size_t FileSize(const std::string &path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  return ec ? 0 : static_cast<size_t>(size);
}

}  // namespace hftest
