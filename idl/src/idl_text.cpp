#include "singularis/msg/idl_text.hpp"

#include "singularis_idl_idl_files.hpp"

#include <cctype>
#include <functional>
#include <set>

namespace singularis::msg {
namespace {

const IdlFile* findFile(IdlFiles files, std::string_view name) {
  for (std::size_t i = 0; i < files.count; ++i)
    if (name == files.files[i].name) return &files.files[i];
  return nullptr;
}

// The file names of the #include directives of an IDL text, in order.
std::vector<std::string> includesOf(std::string_view text) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    std::size_t i = line.find_first_not_of(" \t");
    if (i != std::string_view::npos && line[i] == '#') {
      std::size_t inc = line.find("include", i);
      if (inc != std::string_view::npos) {
        std::size_t open = line.find_first_of("\"<", inc);
        if (open != std::string_view::npos) {
          std::size_t close = line.find_first_of("\">", open + 1);
          if (close != std::string_view::npos) out.emplace_back(line.substr(open + 1, close - open - 1));
        }
      }
    }
    pos = eol + 1;
  }
  return out;
}

// The text without its preprocessor lines.
std::string withoutDirectives(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    std::size_t i = line.find_first_not_of(" \t");
    if (i == std::string_view::npos || line[i] != '#') {
      out.append(line);
      out.push_back('\n');
    }
    pos = eol + 1;
  }
  return out;
}

// Tokens of an IDL text (identifiers and single punctuation characters), comments, strings and
// preprocessor lines skipped.
std::vector<std::string> tokenize(std::string_view t) {
  std::vector<std::string> tokens;
  std::size_t i = 0;
  bool line_start = true;
  while (i < t.size()) {
    const char c = t[i];
    if (c == '\n') {
      line_start = true;
      ++i;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (line_start && c == '#') {
      while (i < t.size() && t[i] != '\n') ++i;
      continue;
    }
    line_start = false;
    if (c == '/' && i + 1 < t.size() && t[i + 1] == '/') {
      while (i < t.size() && t[i] != '\n') ++i;
      continue;
    }
    if (c == '/' && i + 1 < t.size() && t[i + 1] == '*') {
      const std::size_t end = t.find("*/", i + 2);
      i = end == std::string_view::npos ? t.size() : end + 2;
      continue;
    }
    if (c == '"') {
      ++i;
      while (i < t.size() && t[i] != '"') i += (t[i] == '\\') ? 2 : 1;
      ++i;
      continue;
    }
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') {
      const std::size_t start = i;
      while (i < t.size() && (std::isalnum(static_cast<unsigned char>(t[i])) || t[i] == '_')) ++i;
      tokens.emplace_back(t.substr(start, i - start));
      continue;
    }
    tokens.emplace_back(1, c);
    ++i;
  }
  return tokens;
}

// The struct types a file defines, fully qualified by their enclosing modules.
void collectStructs(const IdlFile& file, std::vector<IdlType>& out) {
  const std::vector<std::string> tok = tokenize(file.text);
  // One entry per open brace: the module name for a module scope, empty for any other scope.
  std::vector<std::string> scopes;
  std::vector<bool> is_module;
  for (std::size_t i = 0; i < tok.size(); ++i) {
    const std::string& s = tok[i];
    if ((s == "module" || s == "struct") && i + 2 < tok.size() && tok[i + 2] == "{") {
      const bool module = s == "module";
      if (!module) {
        std::string name;
        for (std::size_t k = 0; k < scopes.size(); ++k)
          if (is_module[k]) name += scopes[k] + "::";
        out.push_back({name + tok[i + 1], file.name});
      }
      scopes.push_back(tok[i + 1]);
      is_module.push_back(module);
      i += 2;
    } else if (s == "{") {
      scopes.emplace_back();
      is_module.push_back(false);
    } else if (s == "}" && !scopes.empty()) {
      scopes.pop_back();
      is_module.pop_back();
    }
  }
}

const IdlType* findType(const std::vector<IdlType>& types, std::string_view name) {
  for (const IdlType& t : types) {
    if (t.name == name) return &t;
  }
  for (const IdlType& t : types) {
    const std::size_t colon = t.name.rfind("::");
    if (colon != std::string::npos && std::string_view(t.name).substr(colon + 2) == name) return &t;
  }
  return nullptr;
}

}  // namespace

IdlFiles frameworkIdlFiles() { return detail::frameworkIdlFiles(); }

std::vector<IdlType> idlTypes(IdlFiles files) {
  std::vector<IdlType> v;
  for (std::size_t i = 0; i < files.count; ++i) collectStructs(files.files[i], v);
  return v;
}

const std::vector<IdlType>& idlTypes() {
  static const std::vector<IdlType> types = idlTypes(frameworkIdlFiles());
  return types;
}

std::string idlText(std::string_view type_name, IdlFiles files) {
  const std::vector<IdlType> types = idlTypes(files);
  const IdlType* type = findType(types, type_name);
  if (type == nullptr) return {};
  const IdlFiles framework = frameworkIdlFiles();
  std::string out;
  std::set<std::string> done;
  bool missing = false;
  std::function<void(const std::string&)> add = [&](const std::string& file_name) {
    if (!done.insert(file_name).second) return;
    const IdlFile* file = findFile(files, file_name);
    if (file == nullptr) file = findFile(framework, file_name);
    if (file == nullptr) {
      missing = true;
      return;
    }
    for (const std::string& dep : includesOf(file->text)) add(dep);
    if (!out.empty()) out += "\n";
    out += "// ---- " + file_name + " ----\n";
    out += withoutDirectives(file->text);
  };
  add(type->file);
  return missing ? std::string() : out;
}

std::string idlText(std::string_view type_name) { return idlText(type_name, frameworkIdlFiles()); }

std::string idlFileText(std::string_view file_name) {
  const IdlFile* file = findFile(frameworkIdlFiles(), file_name);
  return file == nullptr ? std::string() : std::string(file->text);
}

std::vector<std::string> idlFileNames() {
  const IdlFiles files = frameworkIdlFiles();
  std::vector<std::string> names;
  for (std::size_t i = 0; i < files.count; ++i) names.emplace_back(files.files[i].name);
  return names;
}

}  // namespace singularis::msg
