// The texts made from the verb table: the program's usage, each verb's --help (CLI11's formatter
// over the same CLI::App that parses the verb), the bash completion script, the version.
#include "args.hpp"
#include "verbs.hpp"

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <fastrtps/config.h>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <iostream>
#include <sstream>

#ifndef SINGULARIS_VERSION
#error "SINGULARIS_VERSION is defined by tools/singularis/CMakeLists.txt (the project's version)"
#endif

namespace singularis::cli {

std::string programUsage() {
  std::ostringstream out;
  out << "usage: singularis VERB [options]   (singularis VERB --help: the verb's options)\n"
         "       singularis --version\n"
         "verbs:\n";
  for (const VerbSpec& v : verbSpecs()) {
    if (v.isSubverb()) continue;
    std::string name = v.name;
    name.resize(std::max<std::size_t>(name.size() + 1, 11), ' ');
    out << "  " << name << v.summary << "\n";
  }
  out << "Exit status: 0 success, 1 the run failed, 2 bad command line or input file (some verbs say more).\n";
  return out.str();
}

std::string verbHelp(const VerbSpec& verb) {
  CLI::App app;
  describeVerb(app, verb);
  return app.help();
}

namespace {

// Names completion asks the program for (singularis completion names KIND), by option.
const char* namesKind(const std::string& option) {
  if (option == "scenario" || option == "scenarios") return "scenarios";
  if (option == "controller" || option == "controllers") return "controllers";
  if (option == "activate" || option == "deactivate") return "running-components";
  if (option == "topics") return "topics";
  if (option == "deployment") return "deployments";
  return nullptr;
}

bool takesFiles(const std::string& v) {
  return v.find("FILE") != std::string::npos || v.find("DIR") != std::string::npos || v == "LIB" ||
         v.find(".xml") != std::string::npos || v.find(".mcap") != std::string::npos || v == "OUT";
}

// A value spelled as choices ("on|off", "zstd|lz4|none"): lower-case words only; a placeholder
// (NAME, FILE, NAME|FILE) is never offered as a word.
bool isChoiceList(const std::string& v) {
  if (v.find('|') == std::string::npos) return false;
  for (char c : v)
    if (!(std::islower(static_cast<unsigned char>(c)) || c == '|' || c == '-' || std::isdigit(static_cast<unsigned char>(c))))
      return false;
  return true;
}

// This program's path, for a completion script used where the typed command is not on PATH.
std::string selfPath() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  std::string p = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("singularis");
  std::string out;
  for (char c : p) out += c == '\'' ? std::string("'\\''") : std::string(1, c);  // inside '...'
  return out;
}

// What completion offers: names of `kind` (from the program), plus files if `files`.
std::string namesCompletion(const char* kind, bool files) {
  std::string s = "_singularis_names " + std::string(kind);
  if (files) s += "; COMPREPLY+=( $(compgen -f -- \"$cur\") )";
  return s;
}

// The words completion offers after an option: its choices ("on|off"), names (topics,
// controllers, scenarios, deployments), files, or nothing.
std::string valueCompletion(const OptionSpec& o) {
  const std::string& v = o.value;
  if (isChoiceList(v)) {
    std::string words = v;
    for (char& c : words)
      if (c == '|') c = ' ';
    return "COMPREPLY=( $(compgen -W '" + words + "' -- \"$cur\") )";
  }
  if (const char* kind = namesKind(o.name)) return namesCompletion(kind, takesFiles(v));
  if (takesFiles(v)) return "COMPREPLY=( $(compgen -f -- \"$cur\") )";
  return "COMPREPLY=()";
}

// What completion offers for a verb's positional argument, from its usage: topics for the topic
// sub-verbs, deployments and files for FILE.xml|NAME, files for a FILE, else nothing.
std::string positionalCompletion(const VerbSpec& v) {
  const std::string& u = v.usage;
  if (u.rfind("TOPIC", 0) == 0) return namesCompletion("topics", false);
  if (u.rfind("FILE.xml|NAME", 0) == 0 || u.rfind("FILE.xml", 0) == 0) return namesCompletion("deployments", true);
  if (u.rfind("COMPONENT", 0) == 0) return namesCompletion("running-components", false);
  if (u.find("FILE") != std::string::npos) return "COMPREPLY=( $(compgen -f -- \"$cur\") )";
  return "COMPREPLY=()";
}

}  // namespace

namespace {

// The case arm of one verb (or sub-verb): values after an option, else the options.
void completionArm(std::ostringstream& s, const std::string& pattern, const VerbSpec& v, const char* indent) {
  s << indent << pattern << ")\n";
  if (!v.options.empty()) {
    s << indent << "  case \"$prev\" in\n";
    for (const OptionSpec& o : v.options)
      if (o.kind != OptionSpec::Kind::kFlag)
        s << indent << "    --" << o.name << ") " << valueCompletion(o) << "; return;;\n";
    s << indent << "  esac\n";
  }
  s << indent << "  opts='--help";
  for (const OptionSpec& o : v.options) s << " --" << o.name;
  s << "'; positional() { " << positionalCompletion(v) << "; };;\n";
}

}  // namespace

std::string bashCompletion() {
  std::ostringstream s;
  s << "# bash completion for singularis (made by: singularis completion bash)\n"
       "# Names (topics of the domain, controllers, scenarios, deployments) come from the program:\n"
       "# singularis completion names KIND [--domain N].\n"
       "_singularis_names() {\n"
       "  local dom='' i exe=\"${COMP_WORDS[0]}\"\n"
       "  command -v \"$exe\" >/dev/null 2>&1 || exe='" << selfPath() << "'\n"
       "  for ((i = 1; i < COMP_CWORD; i++)); do [ \"${COMP_WORDS[i]}\" = --domain ] && dom=\"${COMP_WORDS[i+1]}\"; done\n"
       "  COMPREPLY=( $(compgen -W \"$(\"$exe\" completion names \"$1\" ${dom:+--domain \"$dom\"} 2>/dev/null)\" "
       "-- \"${cur##*,}\") )\n"
       "}\n"
       "_singularis() {\n"
       "  local cur=\"${COMP_WORDS[COMP_CWORD]}\" prev=\"${COMP_WORDS[COMP_CWORD-1]}\"\n"
       "  positional() { COMPREPLY=( $(compgen -f -- \"$cur\") ); }\n"
       "  if [ \"$COMP_CWORD\" -eq 1 ]; then\n"
       "    COMPREPLY=( $(compgen -W '";
  for (const VerbSpec& v : verbSpecs())
    if (!v.isSubverb()) s << v.name << " ";
  s << "--help --version' -- \"$cur\") )\n"
       "    return\n"
       "  fi\n"
       "  local opts=''\n"
       "  case \"${COMP_WORDS[1]}\" in\n";
  for (const VerbSpec& v : verbSpecs()) {
    if (v.isSubverb()) continue;
    if (v.subverbs.empty()) {
      completionArm(s, v.name, v, "    ");
      continue;
    }
    std::string words;
    for (const std::string& sub : v.subverbs) words += (words.empty() ? "" : " ") + sub;
    s << "    " << v.name << ")\n"
      << "      if [ \"$COMP_CWORD\" -eq 2 ]; then COMPREPLY=( $(compgen -W '" << words << "' -- \"$cur\") ); return; fi\n"
      << "      case \"${COMP_WORDS[2]}\" in\n";
    for (const std::string& sub : v.subverbs) completionArm(s, sub, verbSpec(v.name + " " + sub), "        ");
    s << "      esac;;\n";
  }
  s << "  esac\n"
       "  if [[ \"$cur\" == -* ]]; then\n"
       "    COMPREPLY=( $(compgen -W \"$opts\" -- \"$cur\") )\n"
       "  else\n"
       "    positional\n"
       "  fi\n"
       "}\n"
       "complete -o filenames -F _singularis singularis\n";
  return s.str();
}

std::string versionText() {
  return std::string("singularis ") + SINGULARIS_VERSION + "\nFast DDS " + FASTRTPS_VERSION_STR + ", Eigen " +
         std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
         std::to_string(EIGEN_MINOR_VERSION) + ", CLI11 " + CLI11_VERSION + "\n";
}

int runCompletionCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, verbSpec("completion"));
  const auto& pos = args.positional();
  const int domain = domainOption(args).value_or(0);  // checked whatever the sub-verb
  if (pos.size() == 2 && pos[0] == "names") {  // (for the script) one name per line
    for (const std::string& n : completionNames(pos[1], domain)) std::cout << n << "\n";
    return 0;
  }
  if (pos.size() != 1 || pos.front() != "bash") throw UsageError("expected the shell: singularis completion bash");
  std::cout << bashCompletion();
  return 0;
}

}  // namespace singularis::cli
