// Rewrites what can be read of a damaged or truncated MCAP file (for example one whose writer
// was killed) as a complete, indexed file with a summary.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "singularis/mcap/reader.hpp"
#include "singularis/mcap/writer.hpp"

namespace singularis::mcap {

struct RecoverOptions {
  /// Used for the output; profile and library default to the input's Header when left empty.
  WriterOptions writer;
  /// Use the compression of the input's first chunk instead of writer.compression.
  bool keep_compression = true;
};

struct RecoverResult {
  std::uint64_t messages = 0;        ///< messages copied to the output
  std::uint64_t chunks_read = 0;     ///< complete, readable chunks of the input
  std::uint64_t chunks_written = 0;
  std::uint64_t schemas = 0;
  std::uint64_t channels = 0;
  std::uint64_t metadata = 0;
  std::uint64_t input_size = 0;
  std::uint64_t cut_offset = 0;      ///< end of the last complete data-section record read
  bool input_complete = false;       ///< the input had DataEnd, Footer and trailing magic
  std::string stop_reason;           ///< why the input scan stopped early ("" if it did not)
  std::vector<Problem> problems;     ///< bad chunks that were skipped
};

/// Reads `in_path` by linear scan (ignoring any summary), skipping bad chunks, and writes every
/// readable schema, channel (same ids), metadata record and message (file order) to `out_path`.
/// Throws Error when the input is not MCAP or the output cannot be written.
RecoverResult recover(const std::string& in_path, const std::string& out_path,
                      const RecoverOptions& options = {});

}  // namespace singularis::mcap
