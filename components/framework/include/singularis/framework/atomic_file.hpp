// Output files: the one rule every program and component here writes a file by.
//
// An output never replaces or writes into anything but a regular file. Given a name that is a
// device node (/dev/null, /dev/sda), a FIFO, a socket, a directory, or a symlink to any of them,
// the write is refused with OutputFileError before anything is created or changed; so is a name
// in a directory that does not exist or cannot be written. A symlink to a regular file (or to a
// name not yet taken in an existing directory) is followed: its target is written and the link
// stays.
//
//  * checkOutputFile(): the check alone, made by each verb before any work starts, so that a run
//    is not made for a file it cannot write.
//  * writeFileAtomically(): a whole text, written to a temporary file beside the target (mkstemp,
//    so two writers never share it) and renamed over it; checked again right before the rename.
//    On any failure the temporary file is removed and the target is left as it was.
//  * AtomicOutputFile: the same for a file written in pieces (a CSV of every step): committed by
//    rename at the end, removed if the run fails.
//  * openOutputFileInPlace(): a file written where it lies, because it must be readable while it
//    grows (an MCAP recording after kill -9): opened without truncation, then fstat: only a
//    regular file is truncated and written.
//
// Used by singularis plant, sim, analyze, record, deploy (--metrics, --record), topic hz --times,
// bridge, security init, the metrics component, the supervisor's reports.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>

namespace singularis::framework {

// A name that must not be written (std::invalid_argument: the command-line tools exit 2). what():
// "OPTION 'PATH': is a character device (an output is written only to a regular file)".
class OutputFileError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// What `path` is, in words ("a character device", "a FIFO", "a directory", "a symlink to a block
// device", ...), or "" for a regular file or a name not taken (nothing is opened).
std::string nonRegularKind(const std::string& path);

// Checks that `path` may be written as an output (see above) and returns the name that will be
// written: `path`, or the target of the symlink it is. `what` begins the message ("--csv").
std::string checkOutputFile(const std::string& path, const std::string& what = "");

// Throws OutputFileError for a name that must not be written, std::runtime_error ("cannot write
// 'PATH': ...") when writing fails.
void writeFileAtomically(const std::string& path, const std::string& text);

class AtomicOutputFile {
 public:
  // Checks `path` (checkOutputFile) and creates the temporary file beside its target.
  explicit AtomicOutputFile(const std::string& path, const std::string& what = "");
  ~AtomicOutputFile();  // removes the temporary file unless committed
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  std::FILE* stream() { return file_; }
  // The temporary file, for a writer that opens it by name (it exists, empty, until commit()).
  const std::string& temporaryPath() const { return tmp_; }
  // Flushes, closes, checks the target again and renames the temporary file over it. Throws
  // std::runtime_error (a write that failed, a full disk) or OutputFileError.
  void commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_, what_, target_, tmp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

// Opens `path` for writing in place, truncated (see above); returns the file descriptor (the
// caller closes it). Throws OutputFileError or std::runtime_error.
int openOutputFileInPlace(const std::string& path, const std::string& what = "");

}  // namespace singularis::framework
