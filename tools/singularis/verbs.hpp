// The verbs of the singularis program and their options, declared once: the dispatch in main,
// each verb's argument parsing (Args, with CLI11), its --help text, the program's usage and the
// bash completion script are all made from this table.
#pragma once

#include <string>
#include <vector>

namespace singularis::cli {

struct OptionSpec {
  enum class Kind { kValue, kFlag, kRepeated };
  std::string name;       // long name, without "--"
  Kind kind = Kind::kValue;
  std::string value;      // what the value is, for the help ("FILE", "N"); empty for a flag
  std::string help;
  char short_name = 0;    // a one-letter alias ('o': -o), or 0
  bool internal = false;  // passed between singularis processes; listed under "Internal options"
};

struct VerbSpec {
  std::string name;
  std::string summary;      // one line, for the program's usage
  std::string usage;        // the arguments after the verb, e.g. "FILE.xml [options]"
  std::vector<OptionSpec> options;
  std::string footer;       // said after the options in --help
  int (*run)(int argc, char** argv) = nullptr;  // null for a sub-verb (its verb dispatches)
  // Sub-verbs ("topic" has "list", "echo", "hz"), each a VerbSpec of its own named "topic list".
  std::vector<std::string> subverbs;
  bool isSubverb() const { return name.find(' ') != std::string::npos; }
};

// Every verb, in the order the usage lists them, each followed by its sub-verbs.
const std::vector<VerbSpec>& verbSpecs();
// The verb named `name`, or nullptr.
const VerbSpec* findVerb(const std::string& name);
// The verb named `name`; a name not in the table is a programming error (std::logic_error).
const VerbSpec& verbSpec(const std::string& name);
// The names of every verb, comma-separated (for "unknown verb" messages).
std::string verbNames();

// "usage: singularis VERB [options]" and one line per verb.
std::string programUsage();
// The verb's --help: usage, summary, every option with its value and help (CLI11's formatter).
std::string verbHelp(const VerbSpec& verb);
// A bash completion script: verbs, then each verb's options (source it, or put it in
// /etc/bash_completion.d/singularis).
std::string bashCompletion();
// The names completion offers for `kind` (one of: topics, controllers, scenarios, deployments,
// running-components), for the script's calls of singularis completion names KIND; topics and
// running components from the domain (a short discovery), the others from the installation.
// An unknown kind gives none.
std::vector<std::string> completionNames(const std::string& kind, int domain);
// "singularis 0.1.0 (Fast DDS 2.9.x, ...)".
std::string versionText();

}  // namespace singularis::cli
