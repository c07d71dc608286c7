// Every subcommand's --help as a user reads it, and --version.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "satstereo/core/version.h"
#include "satstereo/pipeline/finish.h"
#include "test_support.h"

namespace satstereo {
namespace {

TEST(CliHelp, EveryCommandHelpsWithoutInternalDefaults) {
  const std::vector<std::vector<std::string>> commands = {{"info"},
                                                          {"rpc", "project"},
                                                          {"rpc", "localize"},
                                                          {"rpc", "fit"},
                                                          {"rpc", "check"},
                                                          {"rectify"},
                                                          {"pairs"},
                                                          {"dsm"},
                                                          {"config"},
                                                          {"plan"},
                                                          {"run"},
                                                          {"fuse"},
                                                          {"finish"},
                                                          {"match"},
                                                          {"eval", "stereo"},
                                                          {"eval", "dsm"},
                                                          {"synth"}};
  for (std::vector<std::string> command : commands) {
    const std::string name = command.size() == 1 ? command[0] : command[0] + " " + command[1];
    command.push_back("--help");
    const test::CommandResult r = test::RunCli(command);
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << name;
    // A negated flag showed its storage default ("--no-pointing-correction{false}").
    for (const char* internal : {"{false}", "{true}"}) {
      EXPECT_EQ(r.out.find(internal), std::string::npos) << name << " --help shows " << internal << ":\n" << r.out;
    }
  }
}

TEST(CliHelp, DsmAndFinishNameEveryOutput) {
  // ortho.tif and cloud.las were missing from dsm --help.
  for (const char* command : {"dsm", "finish"}) {
    const auto r = test::RunCli({command, "--help"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const std::string& name : RunOutputNames()) {
      EXPECT_NE(r.out.find(name), std::string::npos) << "satstereo " << command << " --help does not name " << name;
    }
  }
}

TEST(CliHelp, VersionIsTheProjectVersion) {
  const test::CommandResult r = test::RunCli({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, std::string("satstereo ") + SATSTEREO_VERSION_STRING + "\n");
}

}  // namespace
}  // namespace satstereo
