// satstereo rpc check IMAGE: the RPC validation report. Exit code 0 when the RPC is usable, the
// missing-RPC code (4) when it has an error-severity issue, so scripts can screen images.

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.h"
#include "command.h"
#include "satstereo/core/error.h"
#include "satstereo/io/options_json.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rpc/rpc_validation.h"

namespace satstereo::cli {

namespace {

class RpcCheckCommand : public LeafCommand {
 public:
  RpcCheckCommand()
      : LeafCommand(
            "check",
            "Validate an RPC: scales, coefficients, vanishing denominators, monotonic height response, localization") {}

  void AddOptions(CLI::App* command) override {
    command->add_option("image", image_, "Image whose RPC is checked")->required();
    AddRpcOption(command, &rpc_file_);
  }

  void Execute() override {
    const RpcModel rpc = ReadRpc(image_, rpc_file_);
    const RpcValidationReport report = ValidateRpc(rpc);
    if (common_.json) {
      nlohmann::json j = RecordToJson(report);
      j["image"] = image_;
      j["rpc_source"] = rpc.source;
      j["ok"] = report.ok();
      std::cout << j.dump(2) << "\n";
    } else {
      const std::string from = rpc.source == image_ ? "" : " (RPC from " + rpc.source + ")";
      std::printf("%s%s\n%s", image_.c_str(), from.c_str(), report.BriefReport().c_str());
    }
    std::fflush(stdout);
    if (!report.ok()) {
      throw Error(ErrorCategory::kMissingRpc, rpc.source + ": the RPC failed validation (see the report above)");
    }
  }

 private:
  std::string image_;
  std::string rpc_file_;
};

}  // namespace

std::unique_ptr<Command> MakeRpcCheckCommand() { return std::make_unique<RpcCheckCommand>(); }

}  // namespace satstereo::cli
