#pragma once

// The fixture of the stage verbs' CLI tests (stages_cli_test.cc, stages_engines_cli_test.cc): a tiny
// city planned with many processing and fusion tiles, the reference `satstereo dsm` run of it, and the
// helpers both files use.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>

#include "satstereo/core/version.h"
#include "test_support.h"

namespace satstereo::test_stages {

namespace fs = std::filesystem;

// A run output's bytes, a LAS file's creation date aside (test::RunOutputBytes).
inline std::string Bytes(const fs::path& path) { return test::RunOutputBytes(path.string()); }

// Entries of `dir` whose name holds ".tmp-" (the temporaries of jobs and fused tiles).
inline std::vector<std::string> Temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().filename().string().find(".tmp-") != std::string::npos) found.push_back(it->path().string());
  }
  return found;
}

inline bool HasProgram(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

// Skips the test without `program`, and fails it when CI=true (scripts/bootstrap.sh installs it).
#define RequireOrSkip(program)                                                           \
  do {                                                                                   \
    if (!HasProgram(program)) {                                                          \
      const char* ci = std::getenv("CI");                                                \
      if (ci && std::string(ci) == "true") FAIL() << program << " is not installed";     \
      GTEST_SKIP() << program << " is not installed (scripts/bootstrap.sh installs it)"; \
    }                                                                                    \
  } while (0)

// The CLI under strace, which kills it with SIGKILL at its k-th write(2); its exit status.
inline int KilledAtWrite(const std::vector<std::string>& args, int k) {
  std::string command =
      "strace -f -qq -o /dev/null -e trace=write -e inject=write:signal=KILL:when=" + std::to_string(k) + " " +
      test::CliPath();
  for (const std::string& a : args) command += " '" + a + "'";
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

inline std::string FirstJob(const std::string& run) {
  return nlohmann::json::parse(std::ifstream(fs::path(run) / "plan.json"))["jobs"][0]["name"];
}

class StagesCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    const auto r =
        test::RunCli({"synth", "--out", dir_->File("data"), "--preset", "tiny", "--views", "3", "--seed", "7", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Many processing tiles and fusion tiles, so that a kill lands between and inside them.
    std::ofstream(dir_->File("config.json")) << R"({"tile_size_px": 128, "fusion": {"tile_cells": 64}})";
    const auto d = test::RunCli(Images({"dsm", "--out", dir_->File("reference"), "-q"}));
    ASSERT_EQ(d.exit_code, 0) << d.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::vector<std::string> Images(std::vector<std::string> args) {
    for (int v = 0; v < 3; ++v) args.push_back(dir_->File("data/view_0" + std::to_string(v) + ".ntf"));
    args.push_back("--labels");
    for (int v = 0; v < 3; ++v) args.push_back(dir_->File("data/view_0" + std::to_string(v) + "_labels.tif"));
    args.push_back("--config");
    args.push_back(dir_->File("config.json"));
    return args;
  }
  static std::string Plan(const test::TempDir& dir) {
    const std::string run = dir.File("run");
    const auto r = test::RunCli(Images({"plan", "--out", run, "-q"}));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return run;
  }
  static void ExpectReferenceBytes(const std::string& run) {
    for (const char* f : {"dsm.tif", "labels.tif", "count.tif", "spread.tif", "uncertainty.tif", "ortho.tif",
                          "labels.tif.aux.xml", "cloud.ply", "cloud.las", "preview.png"}) {
      const std::string a = Bytes(fs::path(dir_->File("reference")) / f);
      EXPECT_FALSE(a.empty()) << f;
      EXPECT_TRUE(a == Bytes(fs::path(run) / f)) << run << ": " << f << " differs from satstereo dsm's";
    }
  }
  inline static test::TempDir* dir_ = nullptr;
};

}  // namespace satstereo::test_stages
