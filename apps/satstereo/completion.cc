#include "completion.h"

#include <vector>

namespace satstereo::cli {

namespace {

// "word1 word2": the option names of `app` (long and short) and its subcommands.
std::string WordsOf(const CLI::App& app) {
  std::string words;
  const auto add = [&](const std::string& w) {
    if (!words.empty()) words += ' ';
    words += w;
  };
  for (const CLI::Option* o : app.get_options()) {
    for (const std::string& name : o->get_lnames()) add("--" + name);
    for (const std::string& name : o->get_snames()) add("-" + name);
  }
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) add(sub->get_name());
  return words;
}

// One `case` arm per command path ("satstereo rpc fit" is "rpc/fit"), depth first, and the paths of
// the subcommands as a case pattern ("info|rpc|rpc/project|...").
void AddCases(const CLI::App& app, const std::string& path, std::string* cases, std::string* paths) {
  *cases += "    \"" + path + "\") words=\"" + WordsOf(app) + "\" ;;\n";
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    const std::string sub_path = path.empty() ? sub->get_name() : path + "/" + sub->get_name();
    *paths += (paths->empty() ? "" : "|") + sub_path;
    AddCases(*sub, sub_path, cases, paths);
  }
}

}  // namespace

std::string BashCompletion(const CLI::App& app) {
  std::string cases, paths;
  AddCases(app, "", &cases, &paths);
  return "# bash completion of satstereo (made by `satstereo --bash-completion` from its parser)\n"
         "_satstereo() {\n"
         "  local cur=${COMP_WORDS[COMP_CWORD]} path=\"\" words=\"\" i w\n"
         "  # The command path: the words before the cursor that are subcommands of the path so far.\n"
         "  for ((i = 1; i < COMP_CWORD; ++i)); do\n"
         "    w=${COMP_WORDS[i]}\n"
         "    [[ $w == -* ]] && continue\n"
         "    case \"${path:+$path/}$w\" in\n"
         "      " +
         paths +
         ") path=\"${path:+$path/}$w\" ;;\n"
         "    esac\n"
         "  done\n"
         "  case \"$path\" in\n" +
         cases +
         "  esac\n"
         "  if [[ $cur == -* ]]; then\n"
         "    COMPREPLY=($(compgen -W \"$words\" -- \"$cur\"))\n"
         "  else\n"
         "    # Subcommands, and the files the commands read.\n"
         "    COMPREPLY=($(compgen -W \"$(for w in $words; do [[ $w == -* ]] || echo \"$w\"; done)\" -- \"$cur\") "
         "$(compgen -f -- \"$cur\"))\n"
         "  fi\n"
         "}\n"
         "complete -o filenames -F _satstereo satstereo\n";
}

}  // namespace satstereo::cli
