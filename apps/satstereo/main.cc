// satstereo: the command-line tool. It parses options and calls the library; no algorithm lives here.
// Exit codes: 0 success, 1 unexpected internal error, 2 usage error, 3..10 one per error category
// (satstereo::ExitCodeFor; README.md lists them).

#include <gdal.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <new>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cli_support.h"
#include "command.h"
#include "completion.h"
#include "renamed_flags.h"
#include "run_options.h"
#include "satstereo/core/error.h"
#include "satstereo/core/invocation.h"
#include "satstereo/core/version.h"

int main(int argc, char** argv) {
  using namespace satstereo;
  SetInvocation(argc, argv);
  CLI::App app{"satstereo: digital surface models and label maps from incidental satellite images with RPCs"};
  app.require_subcommand(1);
  // GDAL's block cache would take 5 % of the RAM while the mosaics are written: a bounded one, unless
  // the user chose (GDAL_CACHEMAX).
  if (std::getenv("GDAL_CACHEMAX") == nullptr) GDALSetCacheMax64(std::int64_t{32} << 20);
  app.set_version_flag("--version", std::string("satstereo ") + LibraryVersion());
  // Past a file-size limit (ulimit -f) the kernel would kill the process without a word; ignored, the
  // write fails with EFBIG and the run stops with its I/O error (exit 8), its outputs never partial.
  std::signal(SIGXFSZ, SIG_IGN);

  // In the order of `satstereo --help`.
  std::vector<std::unique_ptr<cli::Command>> commands;
  for (const auto make : {cli::MakeInfoCommand, cli::MakeRpcCommand, cli::MakeRectifyCommand, cli::MakePairsCommand,
                          cli::MakeDsmCommand, cli::MakeConfigCommand, cli::MakePlanCommand, cli::MakeRunJobsCommand,
                          cli::MakeFuseCommand, cli::MakeFinishCommand, cli::MakeStatusCommand, cli::MakeMatchCommand,
                          cli::MakeEvalCommand, cli::MakeSynthCommand}) {
    commands.push_back(make());
  }
  std::vector<std::pair<CLI::App*, cli::Command*>> registered;
  for (auto& command : commands) registered.emplace_back(command->Register(&app), command.get());

  // The completion script, made from the parser (cmake --install writes it out; not a subcommand).
  if (argc == 2 && std::string(argv[1]) == "--bash-completion") {
    std::cout << cli::BashCompletion(app);
    return 0;
  }
  const std::vector<std::string> args = cli::WithRenamedFlags(argc, argv);
  std::vector<const char*> arg_pointers;
  for (const std::string& a : args) arg_pointers.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(arg_pointers.size()), arg_pointers.data());
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ValidationError& e) {
    if (std::string(e.what()).find(cli::kMissingInputFile) != std::string::npos) {
      std::fprintf(stderr, "satstereo: error (%s): %s\n", EnumName(ErrorCategory::kIo), e.what());
      return ExitCodeFor(ErrorCategory::kIo);
    }
    app.exit(e);
    return 2;
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the reason and a pointer to --help
    return 2;
  }

  const auto fail = [](ErrorCategory category, const std::string& message) {
    std::fprintf(stderr, "satstereo: error (%s): %s\n", EnumName(category), message.c_str());
    return ExitCodeFor(category);
  };
  try {
    for (auto& [sub, command] : registered) {
      if (sub->parsed()) command->Run();
    }
  } catch (const Error& e) {
    std::string message = e.what();
    // A signal stopped the run through its progress callback: say which.
    static const std::string kByCallback = "cancelled by the progress callback";
    if (const int signal = cli::InterruptingSignal();
        e.category() == ErrorCategory::kCancelled && signal != 0 && message.starts_with(kByCallback)) {
      message = std::string("interrupted by ") +
                (signal == SIGTERM  ? "SIGTERM"
                 : signal == SIGINT ? "SIGINT"
                                    : "a signal") +
                message.substr(kByCallback.size());
    }
    std::fflush(stdout);
    return fail(e.category(), message);
  } catch (const cli::ExitStatus& status) {
    std::cout.flush();
    if (std::fflush(stdout) != 0 || std::ferror(stdout) || !std::cout) {
      return fail(ErrorCategory::kIo, "cannot write to the standard output (disk full?)");
    }
    return status.code;
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // a usage error only a command can tell (dsm without --out or an s2p out_dir)
    return 2;
  } catch (const std::bad_alloc&) {
    return fail(ErrorCategory::kOutOfMemoryBudget, "out of memory");
  } catch (const cv::Exception& e) {
    // OpenCV's allocator failing (ulimit -v, an allocation past the RAM): out of memory, not a bug.
    if (e.code == cv::Error::StsNoMem) return fail(ErrorCategory::kOutOfMemoryBudget, "out of memory (" + e.err + ")");
    std::fprintf(stderr, "satstereo: internal error: %s\n", e.what());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    return fail(ErrorCategory::kIo, e.what());  // a file or folder the library did not check first
  } catch (const std::ios_base::failure& e) {
    return fail(ErrorCategory::kIo, e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satstereo: internal error: %s\n", e.what());
    return 1;
  }
  // What went to standard output must have arrived: a full disk or /dev/full is an I/O error, not
  // a success with nothing written.
  std::cout.flush();
  if (std::fflush(stdout) != 0 || std::ferror(stdout) || !std::cout) {
    return fail(ErrorCategory::kIo, "cannot write to the standard output (disk full?)");
  }
  return 0;
}
