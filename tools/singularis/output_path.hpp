// An output file named on the command line (record -o, deploy --record and --metrics, sim --csv,
// --json and --markdown, analyze --json and --csv, plant --csv, topic hz --times): checked before
// anything starts, so that no run is made for a file it cannot write, an existing directory or
// device is never removed or overwritten, and an existing file is replaced only when asked
// (--overwrite, as rosbag2 refuses an existing output).
//
// (The write itself is framework::writeFileAtomically or the verb's own writer; this check is
// the one every verb makes first.)
#pragma once

#include "args.hpp"

#include <string>

namespace singularis::cli {

// Throws UsageError naming the option and the path: a path that exists and is not a regular file
// (a directory, a device), an existing file without `overwrite` ("... exists; give --overwrite to
// replace it"), a directory that does not exist or cannot be written in.
void checkOutputPath(const std::string& option, const std::string& path, bool overwrite);

// Only the overwrite rule (and no directory or device as output), for a verb whose own writer
// reports a missing or unwritable directory when it creates the file (sim, analyze, plant, hz).
void checkNoOverwrite(const std::string& option, const std::string& path, bool overwrite);

// checkNoOverwrite for each of `options` the command line gives, with its --overwrite flag.
void checkOutputPaths(const Args& args, const std::vector<std::string>& options);

}  // namespace singularis::cli
