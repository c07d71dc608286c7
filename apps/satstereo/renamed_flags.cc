#include "renamed_flags.h"

#include <array>
#include <cstdio>
#include <string_view>

namespace satstereo::cli {

namespace {

struct RenamedFlag {
  std::array<std::string_view, 2> commands;  // the subcommands that had it ("" for none)
  std::string_view old_name, name;
};

// aoi_utm became aoi_map when the grid could be any projected CRS; `pairs --max` was the only flag
// not named after its key (max_pairs).
constexpr RenamedFlag kRenamed[] = {{{"dsm", "plan"}, "--aoi-utm", "--aoi-map"},
                                    {{"pairs", ""}, "--max", "--max-pairs"}};

}  // namespace

std::vector<std::string> WithRenamedFlags(int argc, const char* const* argv) {
  std::vector<std::string> args(argv, argv + argc);
  if (argc < 2) return args;
  const std::string_view command = argv[1];
  for (std::size_t i = 2; i < args.size(); ++i) {
    if (args[i] == "--") break;  // what follows is positional
    for (const RenamedFlag& r : kRenamed) {
      if (command != r.commands[0] && command != r.commands[1]) continue;
      const std::string_view arg = args[i];
      if (arg != r.old_name &&
          !(arg.starts_with(r.old_name) && arg.size() > r.old_name.size() && arg[r.old_name.size()] == '=')) {
        continue;
      }
      std::fprintf(stderr,
                   "satstereo %s: warning: %.*s is now %.*s; the old name will not be read after this version\n",
                   argv[1], static_cast<int>(r.old_name.size()), r.old_name.data(), static_cast<int>(r.name.size()),
                   r.name.data());
      args[i] = std::string(r.name) + std::string(arg.substr(r.old_name.size()));
    }
  }
  return args;
}

}  // namespace satstereo::cli
