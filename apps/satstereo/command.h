#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "cli_support.h"

namespace satstereo::cli {

// A subcommand: registers its options on the parser, then runs when selected. Run() only calls the
// library and prints; errors propagate as satstereo::Error to main(), which maps them to exit codes.
class Command {
 public:
  virtual ~Command() = default;
  virtual CLI::App* Register(CLI::App* app) = 0;
  virtual void Run() = 0;
};

// A command that does one thing (every command but the groups and `config`, which prints JSON and
// nothing else): its name and one-line description given once, its own options, then the common ones
// (-q, --json). Run() routes the library's log for -q, then calls Execute().
class LeafCommand : public Command {
 public:
  CLI::App* Register(CLI::App* app) final;
  void Run() final;

 protected:
  LeafCommand(std::string name, std::string description);
  virtual void AddOptions(CLI::App* command) = 0;
  virtual void Execute() = 0;

  CommonOptions common_;

 private:
  std::string name_, description_;
};

// Thrown by a command whose outcome is an exit code of its own (status: 11 incomplete, 12 failed)
// once it has printed everything; main() returns the code.
struct ExitStatus {
  int code = 0;
};

std::unique_ptr<Command> MakeInfoCommand();
std::unique_ptr<Command> MakeMatchCommand();
std::unique_ptr<Command> MakeSynthCommand();
std::unique_ptr<Command> MakeRectifyCommand();
std::unique_ptr<Command> MakePairsCommand();
std::unique_ptr<Command> MakeDsmCommand();
std::unique_ptr<Command> MakeConfigCommand();  // the keys of the configuration dsm and plan read
std::unique_ptr<Command> MakePlanCommand();    // the stages of a run
std::unique_ptr<Command> MakeRunJobsCommand();
std::unique_ptr<Command> MakeFuseCommand();
std::unique_ptr<Command> MakeFinishCommand();
std::unique_ptr<Command> MakeStatusCommand();
std::unique_ptr<Command> MakeEvalCommand();
std::unique_ptr<Command> MakeRpcCommand();  // with the children below
std::unique_ptr<Command> MakeRpcProjectCommand();
std::unique_ptr<Command> MakeRpcLocalizeCommand();
std::unique_ptr<Command> MakeRpcFitCommand();
std::unique_ptr<Command> MakeRpcCheckCommand();

}  // namespace satstereo::cli
