// Writing a result file whole or not at all: the text goes to a temporary file beside `path`
// (mkstemp, so two writers never share it), then is renamed over `path`. On any failure the
// temporary file is removed and std::runtime_error names the file and the system's reason; `path`
// is left as it was. Used by every program and component here that writes a result (metrics,
// reports, sim and analyze outputs).
#pragma once

#include <string>

namespace singularis::framework {

void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace singularis::framework
