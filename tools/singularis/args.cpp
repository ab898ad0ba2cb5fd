#include "args.hpp"

#include "singularis/framework/atomic_file.hpp"
#include "singularis/framework/deployment.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <filesystem>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <sstream>

namespace singularis::cli {

namespace {

// "usage: singularis VERB USAGE", then what the verb does (CLI11 would say the description first,
// then "Usage: NAME [OPTIONS]").
class VerbFormatter : public CLI::Formatter {
 public:
  VerbFormatter(std::string usage, std::string summary) : usage_(std::move(usage)), summary_(std::move(summary)) {}
  std::string make_description(const CLI::App*) const override { return ""; }
  std::string make_usage(const CLI::App*, std::string) const override {
    return "usage: " + usage_ + "\n" + summary_ + "\n";
  }

 private:
  std::string usage_, summary_;
};

constexpr const char* kPositional = "arguments";

}  // namespace

void describeVerb(CLI::App& app, const VerbSpec& verb) {
  app.name("singularis " + verb.name);
  app.footer(verb.footer);
  app.formatter(std::make_shared<VerbFormatter>("singularis " + verb.name + " " + verb.usage, verb.summary));
  app.set_help_flag("-h,--help", "print this help and exit");
  app.allow_extras(true);  // unknown options are reported by Args, naming the valid ones
  for (const OptionSpec& o : verb.options) {
    const std::string names = (o.short_name ? std::string("-") + o.short_name + "," : std::string()) + "--" + o.name;
    CLI::Option* opt = nullptr;
    if (o.kind == OptionSpec::Kind::kFlag) {
      opt = app.add_flag(names, o.help);
    } else {
      opt = app.add_option(names, o.help)->type_name(o.value)->expected(1)->allow_extra_args(false);
      if (o.kind == OptionSpec::Kind::kRepeated) opt->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    }
    if (o.internal) opt->group("Internal options (between singularis processes)");
  }
  app.add_option(kPositional)->expected(0, -1)->group("");
}

Args::Args(int argc, char** argv, int first, const VerbSpec& verb) {
  CLI::App app;
  describeVerb(app, verb);
  std::vector<std::string> words;
  for (int i = argc - 1; i >= first; --i) words.emplace_back(argv[i]);  // CLI11 takes them reversed
  // An option given twice is an error (CLI11 would keep the last): counted before parsing.
  std::map<std::string, int> given;
  for (const std::string& w : words) {
    if (w.rfind("--", 0) != 0 || w.size() == 2) continue;
    const std::string name = w.substr(2, w.find('=') == std::string::npos ? std::string::npos : w.find('=') - 2);
    for (const OptionSpec& o : verb.options) {
      if (o.name != name) continue;
      if (o.kind != OptionSpec::Kind::kRepeated && ++given[name] == 2) throw UsageError("option --" + name + " given twice");
      // CLI11 would read --flag=no as false and --flag=yes as true: a flag is given or not.
      if (o.kind == OptionSpec::Kind::kFlag && w.find('=') != std::string::npos)
        throw UsageError("option --" + name + " is a flag and takes no value (got '" + w + "')");
    }
  }
  try {
    app.parse(words);
  } catch (const CLI::CallForHelp&) {
    throw HelpRequested(app.help());
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  for (const std::string& extra : app.remaining()) {
    if (extra.size() > 1 && extra[0] == '-') {
      std::string valid;
      for (const OptionSpec& o : verb.options) valid += " --" + o.name;
      throw UsageError("unknown option " + extra + " (valid:" + valid + "; singularis " + verb.name + " --help)");
    }
    positional_.push_back(extra);
  }
  for (const std::string& p : app.get_option(kPositional)->results()) positional_.push_back(p);
  for (const OptionSpec& o : verb.options) {
    const CLI::Option* opt = app.get_option("--" + o.name);
    if (opt->count() == 0) continue;
    // No option takes an empty value: it would silently mean "the default" or an empty name.
    for (const std::string& r : opt->results())
      if (o.kind != OptionSpec::Kind::kFlag && r.empty())
        throw UsageError("--" + o.name + ": expected " + o.value + ", got an empty value");
    if (o.kind == OptionSpec::Kind::kFlag)
      values_[o.name] = "";
    else if (o.kind == OptionSpec::Kind::kRepeated)
      repeated_[o.name] = opt->results();
    else
      values_[o.name] = opt->results().front();
  }
}

const std::string& Args::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw UsageError("option --" + name + " is required");
  return it->second;
}

std::vector<std::string> Args::getAll(const std::string& name) const {
  auto it = repeated_.find(name);
  return it == repeated_.end() ? std::vector<std::string>{} : it->second;
}

std::string Args::getOr(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

void checkOutputOptions(const Args& args, const std::vector<std::string>& options) {
  std::vector<std::pair<std::string, std::filesystem::path>> seen;
  for (const std::string& o : options) {
    if (!args.has(o)) continue;
    const std::string target = framework::checkOutputFile(args.get(o), "--" + o);
    std::error_code ec;
    const std::filesystem::path p = std::filesystem::weakly_canonical(target, ec);
    for (const auto& [other, q] : seen)
      if (p == q) throw UsageError("--" + o + " and --" + other + " name the same file '" + args.get(o) + "'");
    seen.emplace_back(o, p);
  }
}

namespace {

// A decimal number as a person writes it: [+-]digits[.digits][e[+-]digits]. strtod alone would
// also take hexadecimal ("0x50"), "inf", "nan" and leading blanks.
bool isDecimal(const std::string& s) {
  static const std::regex re("^[+-]?([0-9]+(\\.[0-9]*)?|\\.[0-9]+)([eE][+-]?[0-9]+)?$");
  return std::regex_match(s, re);
}

std::string optionName(const std::string& option) { return option.rfind("--", 0) == 0 ? option : "--" + option; }

}  // namespace

double parseNumber(const std::string& text, const std::string& option) {
  errno = 0;
  char* end = nullptr;
  const double v = isDecimal(text) ? std::strtod(text.c_str(), &end) : std::nan("");
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v))
    throw UsageError(optionName(option) + ": expected a finite number, got '" + text + "'");
  return v;
}

double parseNumberIn(const std::string& text, const std::string& option, double lo, double hi, const std::string& what,
                     bool lo_open) {
  const double v = parseNumber(text, option);
  const bool above = lo_open ? v > lo : v >= lo;
  if (!above || !(v <= hi)) {
    std::ostringstream range;
    range << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
    throw UsageError(optionName(option) + ": expected " + what + " in " + range.str() + ", got '" + text + "'");
  }
  return v;
}

long long parseInteger(const std::string& text, const std::string& option, long long lo, long long hi,
                       const std::string& what) {
  static const std::regex digits("^[+-]?[0-9]{1,18}$");
  const std::string expected = optionName(option) + ": expected " + what + ", an integer in [" + std::to_string(lo) +
                               ", " + std::to_string(hi) + "], got '" + text + "'";
  if (!std::regex_match(text, digits)) throw UsageError(expected);
  const long long v = std::stoll(text);
  if (v < lo || v > hi) throw UsageError(expected);
  return v;
}

VectorX parseVector(const std::string& text, int count, const std::string& option) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (count >= 0 && static_cast<int>(parts.size()) != count)
    throw UsageError("--" + option + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                     std::to_string(parts.size()) + " in '" + text + "'");
  if (static_cast<int>(parts.size()) > kMaxDof)
    throw UsageError("--" + option + ": more than " + std::to_string(kMaxDof) + " values");
  VectorX v(static_cast<Eigen::Index>(parts.size()));
  for (size_t i = 0; i < parts.size(); ++i) {
    errno = 0;
    char* end = nullptr;
    const std::string& s = parts[i];
    const double x = isDecimal(s) ? std::strtod(s.c_str(), &end) : std::nan("");
    if (errno != 0 || end != s.c_str() + s.size() || !std::isfinite(x))
      throw UsageError("--" + option + ": value " + std::to_string(i + 1) + " is not a finite number: '" + s + "'");
    v[static_cast<Eigen::Index>(i)] = x;
  }
  return v;
}

std::string parseChoice(const std::string& text, const std::vector<std::string>& choices, const std::string& option) {
  if (std::find(choices.begin(), choices.end(), text) != choices.end()) return text;
  std::string valid;
  for (const auto& c : choices) valid += (valid.empty() ? "" : "|") + c;
  throw UsageError("--" + option + ": expected " + valid + ", got '" + text + "'");
}

}  // namespace singularis::cli

namespace singularis::cli {
int parseDomain(const std::string& text) {
  return static_cast<int>(parseInteger(text, "domain", 0, 232, "a DDS domain id"));
}

std::optional<int> domainOption(const Args& args) {
  if (args.has("domain")) return parseDomain(args.get("domain"));
  const char* env = std::getenv(kDomainVariable);
  if (env == nullptr || *env == '\0') return std::nullopt;
  const std::string text = env;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || end != text.c_str() + text.size() || v < 0 || v > 232)
    throw UsageError(std::string(kDomainVariable) + ": expected a DDS domain id, an integer in [0, 232], got '" + text +
                     "' (unset it or give --domain N)");
  return static_cast<int>(v);
}
}  // namespace singularis::cli

namespace singularis::cli {

std::vector<std::pair<std::string, std::string>> toolSecurity(const Args& args, const std::string& default_identity,
                                                              const framework::Deployment* d) {
  std::string dir;
  if (args.has("keystore"))
    dir = std::filesystem::absolute(args.get("keystore")).lexically_normal().string();
  else if (d != nullptr && d->security.enabled)
    dir = d->security.path;
  if (dir.empty()) {
    if (args.has("identity")) throw UsageError("--identity: needs --keystore DIR (or a deployment with <security>)");
    return {};
  }
  const std::string name = args.has("identity") ? args.get("identity") : default_identity;
  framework::SecurityIdentity id = framework::toolIdentity(name);
  if (name.rfind("tool/", 0) == 0) id = framework::toolIdentity(name.substr(5));
  if (name.rfind("process/", 0) == 0) id = framework::processIdentity(name.substr(8));
  try {
    framework::checkKeystore(dir, id, d);
  } catch (const framework::SecurityError& e) {
    throw UsageError(e.what());
  }
  return framework::securityProperties(dir, id);
}

}  // namespace singularis::cli
