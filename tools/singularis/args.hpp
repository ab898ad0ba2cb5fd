// Command-line parsing shared by the singularis verbs: strict, one-line errors.
#pragma once

#include "verbs.hpp"

#include "singularis/framework/security.hpp"
#include "singularis/model/model.hpp"

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace singularis::cli {

// A usage error: printed as one line "singularis VERB: MESSAGE", exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kUsageExit = 2;

// --help or -h was given: the verb's help, to print on standard output (exit status 0).
class HelpRequested : public std::runtime_error {
 public:
  explicit HelpRequested(const std::string& help) : std::runtime_error(help) {}
};

// The verb's options and its positional arguments on a CLI11 app (its parser and its --help).
void describeVerb(CLI::App& app, const VerbSpec& verb);

// The command line of one verb, parsed by CLI11 against the verb's table (verbs.cpp): options
// --name value, --name=value, -x value for the short aliases, flags, repeatable options.
class Args {
 public:
  // argv[first..]: throws UsageError for an unknown option, a missing value or an option given
  // twice (except the repeatable ones: getAll()), HelpRequested for --help.
  Args(int argc, char** argv, int first, const VerbSpec& verb);

  bool has(const std::string& name) const { return values_.count(name) > 0 || repeated_.count(name) > 0; }
  // Every value of a repeatable option, in command-line order (empty if not given).
  std::vector<std::string> getAll(const std::string& name) const;
  const std::string& get(const std::string& name) const;  // throws if absent
  std::string getOr(const std::string& name, const std::string& fallback) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> repeated_;
  std::vector<std::string> positional_;
};

// The output files named by `options` (those given): each may be written (framework::
// checkOutputFile: a device, a FIFO, a directory or a missing directory is refused), and no two
// name the same file. Throws framework::OutputFileError or UsageError; nothing is created.
void checkOutputOptions(const Args& args, const std::vector<std::string>& options);

// A finite decimal number ([+-]digits[.digits][e[+-]digits]: no hexadecimal, inf, nan, blanks or
// overflow); throws UsageError naming the option ("port" or "--port").
double parseNumber(const std::string& text, const std::string& option);
// The same, in [lo, hi] (or (lo, hi] with lo_open); `what` says what it is ("seconds").
double parseNumberIn(const std::string& text, const std::string& option, double lo, double hi, const std::string& what,
                     bool lo_open = false);
// A decimal integer (digits only: not "1.5", "1e3" or "0x50") in [lo, hi]; `what` says what it
// is ("a TCP port").
long long parseInteger(const std::string& text, const std::string& option, long long lo, long long hi,
                       const std::string& what);
// A comma-separated list of exactly `count` finite numbers (count < 0: any count).
VectorX parseVector(const std::string& text, int count, const std::string& option);
// One of the listed words.
std::string parseChoice(const std::string& text, const std::vector<std::string>& choices,
                        const std::string& option);

}  // namespace singularis::cli

namespace singularis::cli {
// A DDS domain id given on the command line: an integer in [0, 232].
int parseDomain(const std::string& text);
// The environment variable that gives the domain of every verb that takes --domain (as
// ROS_DOMAIN_ID does): --domain N wins over it, and it over a deployment file's domain.
inline constexpr const char* kDomainVariable = "SINGULARIS_DOMAIN_ID";
// --domain N, else SINGULARIS_DOMAIN_ID, else nullopt (the deployment's, or 0). Throws UsageError
// naming the option or the variable.
std::optional<int> domainOption(const Args& args);
}  // namespace singularis::cli

namespace singularis::cli {
// DDS Security for a tool (--keystore DIR [--identity NAME]): the participant properties of
// identity `tool/<default_identity>` (or --identity: "operator", "tool/recorder",
// "process/control") of keystore DIR, after checking it (checkKeystore, against `d` if given).
// Without --keystore: `d`'s <security keystore> if it has one, else no security (empty).
// Throws UsageError naming the identity and the file.
std::vector<std::pair<std::string, std::string>> toolSecurity(const Args& args, const std::string& default_identity,
                                                              const framework::Deployment* d = nullptr);
}  // namespace singularis::cli
