#include "completion.h"

#include <functional>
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

// One `case` arm per command path ("satstereo rpc fit" is "rpc/fit"), depth first.
void AddCases(const CLI::App& app, const std::string& path, std::string* out) {
  *out += "    \"" + path + "\") words=\"" + WordsOf(app) + "\" ;;\n";
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    AddCases(*sub, path.empty() ? sub->get_name() : path + "/" + sub->get_name(), out);
  }
}

}  // namespace

std::string BashCompletion(const CLI::App& app) {
  std::string cases;
  AddCases(app, "", &cases);
  return "# bash completion of satstereo (made by `satstereo --bash-completion` from its parser)\n"
         "_satstereo() {\n"
         "  local cur=${COMP_WORDS[COMP_CWORD]} path=\"\" words=\"\" i w\n"
         "  # The command path: the words before the cursor that are subcommands of the path so far.\n"
         "  for ((i = 1; i < COMP_CWORD; ++i)); do\n"
         "    w=${COMP_WORDS[i]}\n"
         "    [[ $w == -* ]] && continue\n"
         "    case \"${path:+$path/}$w\" in\n" +
         [&] {
           std::string known;
           std::vector<std::string> paths;
           const std::function<void(const CLI::App&, const std::string&)> walk = [&](const CLI::App& a,
                                                                                     const std::string& p) {
             for (const CLI::App* sub : a.get_subcommands([](const CLI::App*) { return true; })) {
               const std::string q = p.empty() ? sub->get_name() : p + "/" + sub->get_name();
               paths.push_back(q);
               walk(*sub, q);
             }
           };
           walk(app, "");
           for (const std::string& p : paths) known += known.empty() ? p : "|" + p;
           return "      " + known + ") path=\"${path:+$path/}$w\" ;;\n";
         }() +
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
