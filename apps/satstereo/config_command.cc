// satstereo config [--markdown]
// The pipeline's configuration with every key at its default (the JSON `dsm --config` reads), or the
// table of its keys (the README's, generated from the option structs' field lists).

#include <iostream>

#include "cli_support.h"
#include "command.h"
#include "satstereo/pipeline/pipeline_config_json.h"

namespace satstereo::cli {

namespace {

class ConfigCommand : public Command {
 public:
  CLI::App* Register(CLI::App* app) override {
    CLI::App* c = app->add_subcommand(
        "config", "The run configuration's keys: every key at its default (JSON), or their table (--markdown)");
    auto* markdown =
        c->add_flag("--markdown", markdown_, "The table of keys, units, ranges and meanings (the README's)");
    c->add_flag("--schema", schema_,
                "The JSON Schema (draft 2020-12) of a configuration file: types, ranges, defaults, no other key")
        ->excludes(markdown);
    return c;
  }

  void Run() override {
    if (schema_) {
      std::cout << PipelineConfigJsonSchema().dump(2) << "\n";
    } else if (markdown_) {
      std::cout << PipelineConfigKeysMarkdown();
    } else {
      std::cout << PipelineConfigToJson(PipelineConfig{}).dump(2) << "\n";
    }
  }

 private:
  bool markdown_ = false, schema_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeConfigCommand() { return std::make_unique<ConfigCommand>(); }

}  // namespace satstereo::cli
