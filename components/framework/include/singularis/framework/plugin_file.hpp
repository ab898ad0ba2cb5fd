// The mark of a Singularis component library, and its check without loading the library.
//
// SINGULARIS_PLUGIN (registry.hpp) puts an ELF note in the library: section ".note.singularis"
// (SHT_NOTE), owner name "Singularis", type kPluginNoteType, a 4-byte descriptor holding the plugin
// ABI version the library was built for. readPluginNote() finds it with plain file reads, so that
// the registry refuses a file that is not a component library before dlopen, which would run the
// file's ELF constructors.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace singularis::framework {

inline constexpr char kPluginNoteSection[] = ".note.singularis";
inline constexpr char kPluginNoteName[] = "Singularis";
inline constexpr std::uint32_t kPluginNoteType = 1;
// Larger files are refused unread.
inline constexpr std::uint64_t kMaxPluginFileSize = std::uint64_t{1} << 30;

namespace detail {
// An ELF note as it lies in the section: namesz, descsz, type, the name padded to 4, the descriptor.
struct PluginNote {
  std::uint32_t namesz;
  std::uint32_t descsz;
  std::uint32_t type;
  char name[12];
  std::int32_t abi_version;
};
static_assert(sizeof(PluginNote) == 28, "an ELF note has no padding but the name's");
}  // namespace detail

struct PluginNoteResult {
  std::optional<int> abi_version;  // the note's, when the file has one
  std::string reason;              // empty: a component library of the expected ABI version
  bool ok() const { return reason.empty(); }
};

// Reads `path` (never executes it): a regular file of at most kMaxPluginFileSize bytes, a 64-bit
// little-endian ELF shared object for this machine, with the note in a section found by name
// through the section header string table; every offset is bounds-checked against the file.
// The reason says what the file is instead: "not an ELF file", "an ELF file without the Singularis
// component note: not built with SINGULARIS_PLUGIN", "built for plugin ABI version N, this
// framework has M", a damaged or truncated ELF file, not a regular file, cannot be opened.
PluginNoteResult readPluginNote(const std::string& path, int expected_abi_version);
// The same of the file open at `fd` (read with pread: its offset is left alone; not closed).
PluginNoteResult readPluginNote(int fd, int expected_abi_version);

// What the dynamic loader will look for when it loads the library: its DT_NEEDED names and its
// DT_RUNPATH (else DT_RPATH) directories, as written ("$ORIGIN" not substituted). For a file whose
// note was read (the same checks of the ELF headers); `reason` is set if its dynamic section is
// damaged.
struct PluginDependencies {
  std::vector<std::string> needed, runpath;
  std::string reason;
};
PluginDependencies readPluginDependencies(int fd);

}  // namespace singularis::framework

// The note of a library built for `abi_version` (SINGULARIS_PLUGIN gives kPluginAbiVersion).
#define SINGULARIS_PLUGIN_NOTE(abi_version)                                                          \
  __attribute__((section(".note.singularis"), used, aligned(4))) static const ::singularis::framework:: \
      detail::PluginNote singularis_plugin_note_ = {sizeof(::singularis::framework::kPluginNoteName), 4,  \
                                                    ::singularis::framework::kPluginNoteType, "Singularis", (abi_version)}
