#include "satstereo/core/atomic_output.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(AtomicOutput, FileAppearsOnlyOnCommit) {
  test::TempDir dir;
  const std::string path = dir.File("dsm.tif");
  AtomicOutput output(path);
  EXPECT_EQ(output.temp_path().substr(output.temp_path().size() - 4), ".tif");  // drivers see the extension
  WriteText(output.temp_path(), "complete");
  EXPECT_EQ(dir.List().size(), 1u);
  EXPECT_FALSE(std::ifstream(path).good());
  output.Commit();
  EXPECT_EQ(ReadText(path), "complete");
  EXPECT_EQ(dir.List(), std::vector<std::string>{"dsm.tif"});
}

TEST(AtomicOutput, AbandonedOutputLeavesNothingAndKeepsThePreviousFile) {
  test::TempDir dir;
  const std::string path = dir.File("report.json");
  WriteText(path, "previous");
  {
    AtomicOutput output(path);
    WriteText(output.temp_path(), "half writ");
    // No Commit: an exception unwound the writer.
  }
  EXPECT_EQ(ReadText(path), "previous");
  EXPECT_EQ(dir.List(), std::vector<std::string>{"report.json"});
}

TEST(AtomicOutput, MissingDirectoryIsAnIoErrorNamingIt) {
  test::TempDir dir;
  EXPECT_TRUE(test::ThrowsError([&] { AtomicOutput output(dir.File("no/such/dir/out.tif")); }, ErrorCategory::kIo,
                                {"does not exist", "no/such/dir"}));
  EXPECT_TRUE(dir.List().empty());
}

int TryReadOnlyDirectory(const std::string& dir) {
  try {
    AtomicOutput output(dir + "/out.tif");
    return 1;  // no error: wrong
  } catch (const Error& e) {
    return e.category() == ErrorCategory::kIo && std::string(e.what()).find("not writable") != std::string::npos ? 0
                                                                                                                 : 2;
  }
}

TEST(AtomicOutput, ReadOnlyDirectoryIsAnIoError) {
  test::TempDir dir;
  const std::string ro = dir.File("ro");
  ASSERT_EQ(::mkdir(ro.c_str(), 0555), 0);
  ::chmod(ro.c_str(), 0555);
  EXPECT_EQ(test::RunUnprivileged(&TryReadOnlyDirectory, ro), 0);
  EXPECT_TRUE(std::filesystem::is_empty(ro));
}

TEST(AtomicOutput, CommitWithoutFileIsAnError) {
  test::TempDir dir;
  AtomicOutput output(dir.File("x.ply"));
  EXPECT_THROW(output.Commit(), Error);
  EXPECT_TRUE(dir.List().empty());
}

}  // namespace
}  // namespace satstereo
