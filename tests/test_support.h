#pragma once

#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "satstereo/core/error.h"
#include "satstereo/core/image.h"
#include "satstereo/core/non_copyable.h"

namespace satstereo::test {

// The folder of real test data (../shared/data, or $SATSTEREO_DATA_DIR).
std::string DataDir();
// DataDir()/relative when it exists, else "".
std::string DataPath(const std::string& relative);
// True when running in CI ($CI == "true"), where missing data is a failure, not a skip.
bool InCi();

// A fresh temporary directory, removed with everything in it at the end of the scope.
class TempDir : NonCopyable {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  // Names of the entries in the directory (sorted).
  std::vector<std::string> List() const;

 private:
  std::string path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
// The path of the satstereo binary under test.
std::string CliPath();

// A file's bytes ("" when it cannot be read).
std::string FileBytes(const std::string& path);
// A run output's bytes as two runs of one plan must share them: a LAS file's header creation date
// (the day it was written) is zeroed, any other file is as it is.
std::string RunOutputBytes(const std::string& path);
// Copies `source` to `path` cut to `fraction` of its size (a truncated input).
void CopyTruncated(const std::string& source, const std::string& path, double fraction = 0.5);

// Success when `f` throws satstereo::Error of `category` whose message holds every one of `contains`;
// the failure says what was thrown instead, or that nothing was.
::testing::AssertionResult ThrowsError(const std::function<void()>& f, ErrorCategory category,
                                       const std::vector<std::string>& contains = {});

// Success when `options.Check()` refuses them with a reason that holds `contains`.
template <typename Options>
::testing::AssertionResult CheckRefuses(const Options& options, const std::string& contains) {
  std::string why;
  if (options.Check(&why)) return ::testing::AssertionFailure() << "Check() accepted the options";
  if (why.find(contains) == std::string::npos) {
    return ::testing::AssertionFailure() << "Check()'s reason \"" << why << "\" does not hold \"" << contains << "\"";
  }
  return ::testing::AssertionSuccess();
}

// Same size and the same bytes in every row.
template <typename T>
bool BitIdentical(const Image<T>& a, const Image<T>& b) {
  if (a.width() != b.width() || a.height() != b.height()) return false;
  for (int y = 0; y < a.height(); ++y) {
    if (std::memcmp(a.row(y), b.row(y), sizeof(T) * a.width()) != 0) return false;
  }
  return true;
}

// Starts the satstereo binary in the background, its output thrown away; WaitCli gives its exit code
// (128 + the signal when a signal ended it).
int SpawnCli(const std::vector<std::string>& args);
int WaitCli(int pid);

// A new temporary folder holding `satstereo synth --preset tiny --views 3 --seed 7`, the three-view
// city the pipeline and dsm tests run on; a failure of synth fails the calling test.
TempDir* NewTinyCity();

// A suite over one tiny city (NewTinyCity), made once before its first test and removed after its last.
class TinyCitySuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { city_ = NewTinyCity(); }
  static void TearDownTestSuite() {
    delete city_;
    city_ = nullptr;
  }
  static std::string CityFile(const std::string& name) { return city_->File(name); }

  inline static TempDir* city_ = nullptr;
};

// Runs the satstereo binary with the arguments (no shell) and collects its output.
CommandResult RunCli(const std::vector<std::string>& args);
// The same with `stdin_text` as the command's standard input.
CommandResult RunCli(const std::vector<std::string>& args, const std::string& stdin_text);
// The same under a resource limit of the child process (setrlimit(resource, limit): RLIMIT_FSIZE,
// RLIMIT_AS, ...).
CommandResult RunCliWithLimit(const std::vector<std::string>& args, int resource, unsigned long long limit,
                              const std::string& stdin_text = "");

// Runs `program` (an absolute path) with the arguments (no shell) and collects its output.
CommandResult RunProgram(const std::string& program, const std::vector<std::string>& args);

// Runs `body` in a child process as an unprivileged user (uid/gid 65534) when the test runs as root
// (permission bits do not stop root), directly otherwise. Returns body's return value, or -1 when
// the child could not drop privileges.
int RunUnprivileged(int (*body)(const std::string&), const std::string& argument);

}  // namespace satstereo::test

// Declares `var` = absolute path of `relative` under the data folder. Skips the test with a clear
// message when the data is absent, and fails instead when CI=true.
#define SATSTEREO_DATA_OR_SKIP(var, relative)                                                          \
  const std::string var = ::satstereo::test::DataPath(relative);                                       \
  if (var.empty()) {                                                                                   \
    if (::satstereo::test::InCi()) {                                                                   \
      FAIL() << "test data " << (relative) << " is missing under " << ::satstereo::test::DataDir()     \
             << " (CI=true: data must be present)";                                                    \
    }                                                                                                  \
    GTEST_SKIP() << "test data " << (relative) << " is missing under " << ::satstereo::test::DataDir() \
                 << "; put ../shared/data beside the repository or set SATSTEREO_DATA_DIR";            \
  }
