// Paths and process helpers for tests.
#ifndef TESTS_UTIL_TEST_ENV_H_
#define TESTS_UTIL_TEST_ENV_H_

#include <string>

namespace hftest {

// <build>/bin/<tool>
std::string ToolPath(const std::string &tool);
// <source>/testdata/<name>
std::string TestDataPath(const std::string &name);
// ../shared/models/<name> (or $HFDRACO_MODELS_DIR/<name>), or "" if that file does not exist
// or HFDRACO_MODELS_DIR is set empty (callers GTEST_SKIP()).
std::string ModelPath(const std::string &name);
// A fresh empty directory for this test (removed and re-created on each call; removed when
// the test process exits unless HFDRACO_KEEP_TEST_FILES is set).
std::string TempDir(const std::string &tag);

struct CommandResult {
  int exit_code = -1;   // exit status, or 128 + signal number if the process was killed
  std::string output;   // stdout and stderr interleaved
};
// Runs `command` through /bin/sh, capturing stdout+stderr.
CommandResult RunCommand(const std::string &command);

std::string ReadFileBytes(const std::string &path);
void WriteFileBytes(const std::string &path, const std::string &bytes);
bool FileExists(const std::string &path);
// Size in bytes, or 0 if the file does not exist.
size_t FileSize(const std::string &path);

}  // namespace hftest

#endif  // TESTS_UTIL_TEST_ENV_H_
