// `satstereo config`: every key of the run configuration at its default, the README's table of keys
// generated from the same field lists (this test fails when the README is stale), and
// config.effective.json holding every field of every section.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "satstereo/pipeline/pipeline_config_json.h"
#include "test_support.h"

namespace satstereo {
namespace {

using test::CommandResult;
using test::RunCli;

std::string ReadmeKeysSection() {
  std::ifstream in(SATSTEREO_README);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::size_t begin = s.find("<!-- config-keys:begin");
  const std::size_t end = s.find("<!-- config-keys:end");
  if (begin == std::string::npos || end == std::string::npos || end < begin) return "no config-keys markers";
  const std::size_t first = s.find('\n', begin) + 1;
  return s.substr(first, end - first);
}

TEST(ConfigCli, TheReadmeTableIsTheGeneratedOne) {
  const CommandResult r = RunCli({"config", "--markdown"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, PipelineConfigKeysMarkdown());
  EXPECT_EQ(ReadmeKeysSection(), r.out) << "README.md's table of keys is stale: run scripts/update_readme_keys.sh";
}

// Every key the writer emits is in the table, and the defaults print as the configuration reads them.
TEST(ConfigCli, TheDefaultsReadBackAndEveryKeyIsDocumented) {
  const CommandResult r = RunCli({"config"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json defaults = nlohmann::json::parse(r.out);
  EXPECT_EQ(defaults, PipelineConfigToJson(PipelineConfig{}));
  EXPECT_EQ(PipelineConfigToJson(PipelineConfigFromJson(defaults, "defaults")), defaults);
  const std::string table = PipelineConfigKeysMarkdown();
  std::size_t keys = 0;
  for (const auto& [key, value] : defaults.items()) {
    if (value.is_object()) {
      for (const auto& [sub, v] : value.items()) {
        EXPECT_NE(table.find("| `" + key + "." + sub + "` |"), std::string::npos) << key << "." << sub;
        ++keys;
      }
    } else {
      EXPECT_NE(table.find("| `" + key + "` |"), std::string::npos) << key;
      ++keys;
    }
  }
  // The two fields that had dropped out of the hand-written reader and writer are there.
  EXPECT_EQ(defaults["fusion"]["registration_window_cells"], 1024);
  EXPECT_EQ(defaults["triangulation"]["projection_grid"], 11);
  EXPECT_EQ(defaults["matching"]["median_radius"], 4);
  EXPECT_FALSE(defaults["matching"].contains("min_disparity")) << "set by each job";
  // One table row per key, and nothing else but the two header lines.
  EXPECT_EQ(static_cast<std::size_t>(std::count(table.begin(), table.end(), '\n')), keys + 2);
}

}  // namespace
}  // namespace satstereo

namespace satstereo {
namespace {

TEST(ConfigCli, TheSchemaValidatesTheDefaultsAndRefusesAMisspeltKey) {
  // Checked by an independent validator: Debian's python3-jsonschema, draft 2020-12.
  test::TempDir dir;
  const test::CommandResult schema = test::RunCli({"config", "--schema"});
  ASSERT_EQ(schema.exit_code, 0) << schema.err;
  std::ofstream(dir.File("schema.json")) << schema.out;
  const test::CommandResult defaults = test::RunCli({"config"});
  ASSERT_EQ(defaults.exit_code, 0);
  std::ofstream(dir.File("config.json")) << defaults.out;
  const char* script = R"py(
import json, sys, jsonschema
schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
check = jsonschema.Draft202012Validator(schema)
config = json.load(open(sys.argv[2]))
assert not list(check.iter_errors(config)), list(check.iter_errors(config))
def refused(edit):
    c = json.loads(json.dumps(config))
    edit(c)
    return any(True for _ in check.iter_errors(c))
assert refused(lambda c: c.update(tile_sise_px=96)), "a misspelt key"
assert refused(lambda c: c["matching"].update(p1=300)), "P1 past its range"
assert refused(lambda c: c["matching"].update(method="sgbm")), "an enum's unknown name"
assert refused(lambda c: c.update(height_range=[-1e308, 1e308])), "heights past 12 km"
assert refused(lambda c: c["fusion"].update(extra=1)), "a misspelt key of a section"
assert not refused(lambda c: c.update(height_range=[-30, 30], utm_epsg=32617, epsg=None) or c.pop("epsg")), "utm_epsg"
print("ok")
)py";
  const test::CommandResult r =
      test::RunProgram("/usr/bin/python3", {"-c", script, dir.File("schema.json"), dir.File("config.json")});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.out, "ok\n");
}

}  // namespace
}  // namespace satstereo
