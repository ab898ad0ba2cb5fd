#include "singularis/framework/plugin_file.hpp"

#include <elf.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <cstring>
#include <vector>

namespace singularis::framework {
namespace {

#if defined(__x86_64__)
constexpr int kHostMachine = EM_X86_64;
#elif defined(__aarch64__)
constexpr int kHostMachine = EM_AARCH64;
#else
#error "readPluginNote: add this machine's ELF e_machine"
#endif

constexpr std::uint64_t kMaxSections = 1u << 16;
constexpr std::uint64_t kMaxNoteSection = 4096;
constexpr std::uint64_t kMaxNameTable = 1u << 20;
constexpr std::uint64_t kMaxDynamicEntries = 1u << 12;
constexpr char kNoNote[] = "an ELF file without the Singularis component note: not built with SINGULARIS_PLUGIN";

class File {
 public:
  explicit File(const std::string& path)
      : fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY)), owned_(true) {}
  explicit File(int fd) : fd_(fd), owned_(false) {}
  ~File() {
    if (owned_ && fd_ >= 0) ::close(fd_);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  int fd() const { return fd_; }
  std::uint64_t size = 0;

  // [offset, offset + n) lies in the file and was read whole.
  bool read(std::uint64_t offset, std::uint64_t n, void* out) const {
    if (offset > size || n > size - offset) return false;
    auto* p = static_cast<char*>(out);
    while (n > 0) {
      const ssize_t got = ::pread(fd_, p, n, static_cast<off_t>(offset));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) return false;
      p += got;
      offset += static_cast<std::uint64_t>(got);
      n -= static_cast<std::uint64_t>(got);
    }
    return true;
  }

 private:
  int fd_;
  bool owned_;
};

std::string kindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string damaged(const std::string& what, std::uint64_t size) {
  return "a truncated or damaged ELF file: " + what + " lies outside its " + std::to_string(size) + " bytes";
}

std::uint64_t align4(std::uint64_t n) { return (n + 3) & ~std::uint64_t{3}; }

// The ABI version in the notes of `section` (its bytes), or a reason.
PluginNoteResult readNotes(const std::vector<char>& section, int expected) {
  PluginNoteResult r;
  std::uint64_t at = 0;
  while (section.size() - at >= 12) {
    std::uint32_t h[3];
    std::memcpy(h, section.data() + at, sizeof h);
    const std::uint64_t name_at = at + 12;
    const std::uint64_t desc_at = name_at + align4(h[0]);
    const std::uint64_t next = desc_at + align4(h[1]);
    if (next > section.size()) break;
    if (h[0] == sizeof(kPluginNoteName) && std::memcmp(section.data() + name_at, kPluginNoteName, h[0]) == 0 &&
        h[2] == kPluginNoteType && h[1] == 4) {
      std::int32_t version;
      std::memcpy(&version, section.data() + desc_at, 4);
      r.abi_version = version;
      if (version != expected)
        r.reason = "built for plugin ABI version " + std::to_string(version) + ", this framework has " +
                   std::to_string(expected) + ": rebuild it";
      return r;
    }
    at = next;
  }
  r.reason = std::string("a damaged Singularis component note (section ") + kPluginNoteSection +
             " holds no note 'Singularis' of type " + std::to_string(kPluginNoteType) + " with a 4-byte version)";
  return r;
}

// The section headers and their name table of the ELF shared object `f` (whose size is set), or a
// reason it is not one for this machine.
struct Sections {
  std::vector<Elf64_Shdr> headers;
  std::vector<char> names;
  // The section's name, or "" when it has none that fits the table.
  std::string nameOf(const Elf64_Shdr& s) const {
    if (s.sh_name >= names.size()) return {};
    const char* name = names.data() + s.sh_name;
    const std::size_t room = names.size() - s.sh_name;
    return strnlen(name, room) == room ? std::string() : std::string(name);
  }
};

std::string readSections(File& f, Sections& out) {
  struct stat st {};
  if (::fstat(f.fd(), &st) != 0) return std::string("cannot be read: ") + std::strerror(errno);
  if (!S_ISREG(st.st_mode)) return kindOf(st.st_mode) + ", not a library file";
  f.size = static_cast<std::uint64_t>(st.st_size);
  if (f.size > kMaxPluginFileSize)
    return "a file of " + std::to_string(f.size) + " bytes, more than the " + std::to_string(kMaxPluginFileSize) +
           " a component library may have";

  Elf64_Ehdr eh{};
  if (f.size < EI_NIDENT || !f.read(0, EI_NIDENT, eh.e_ident) || std::memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0)
    return f.size == 0 ? "not an ELF file (it is empty)" : "not an ELF file";
  if (eh.e_ident[EI_CLASS] != ELFCLASS64) return "a 32-bit ELF file (expected a 64-bit shared object)";
  if (eh.e_ident[EI_DATA] != ELFDATA2LSB) return "a big-endian ELF file (expected little-endian)";
  if (!f.read(0, sizeof eh, &eh)) return damaged("its ELF header", f.size);
  if (eh.e_type != ET_DYN) return "an ELF file of type " + std::to_string(eh.e_type) + ", not a shared object (ET_DYN)";
  if (eh.e_machine != kHostMachine)
    return "an ELF file for machine " + std::to_string(eh.e_machine) + ", this one is " + std::to_string(kHostMachine);
  if (eh.e_shoff == 0) return std::string(kNoNote) + " (it has no section headers)";
  if (eh.e_shentsize != sizeof(Elf64_Shdr))
    return "a damaged ELF file: section header size " + std::to_string(eh.e_shentsize) + ", expected " +
           std::to_string(sizeof(Elf64_Shdr));

  // Section 0 holds the counts when they do not fit the header (extended numbering).
  Elf64_Shdr first{};
  if (!f.read(eh.e_shoff, sizeof first, &first)) return damaged("its section header table", f.size);
  const std::uint64_t count = eh.e_shnum != 0 ? eh.e_shnum : first.sh_size;
  const std::uint64_t names_index = eh.e_shstrndx != SHN_XINDEX ? eh.e_shstrndx : first.sh_link;
  if (count == 0 || count > kMaxSections) return "a damaged ELF file: " + std::to_string(count) + " sections";
  out.headers.resize(count);
  if (!f.read(eh.e_shoff, count * sizeof(Elf64_Shdr), out.headers.data()))
    return damaged("its section header table (" + std::to_string(count) + " entries at offset " +
                       std::to_string(eh.e_shoff) + ")",
                   f.size);
  if (names_index == SHN_UNDEF || names_index >= count || out.headers[names_index].sh_type != SHT_STRTAB)
    return "a damaged ELF file: no section name table";
  const Elf64_Shdr& names_header = out.headers[names_index];
  if (names_header.sh_size > kMaxNameTable)
    return "a damaged ELF file: a section name table of " + std::to_string(names_header.sh_size) + " bytes";
  out.names.resize(names_header.sh_size);
  if (!f.read(names_header.sh_offset, out.names.size(), out.names.data()))
    return damaged("its section name table", f.size);
  return {};
}

PluginNoteResult readNote(File& f, int expected) {
  PluginNoteResult r;
  auto refuse = [&](std::string why) {
    r.reason = std::move(why);
    return r;
  };
  Sections sections;
  if (std::string why = readSections(f, sections); !why.empty()) return refuse(why);
  for (const Elf64_Shdr& s : sections.headers) {
    if (sections.nameOf(s) != kPluginNoteSection) continue;
    if (s.sh_type != SHT_NOTE)
      return refuse(std::string("a damaged Singularis component note: section ") + kPluginNoteSection +
                    " is not of type SHT_NOTE");
    if (s.sh_size > kMaxNoteSection)
      return refuse(std::string("a damaged Singularis component note: section ") + kPluginNoteSection + " has " +
                    std::to_string(s.sh_size) + " bytes");
    std::vector<char> notes(s.sh_size);
    if (!f.read(s.sh_offset, notes.size(), notes.data()))
      return refuse(damaged(std::string("its section ") + kPluginNoteSection, f.size));
    return readNotes(notes, expected);
  }
  return refuse(kNoNote);
}

std::vector<std::string> splitPath(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t colon = std::min(s.find(':', start), s.size());
    if (colon > start) out.push_back(s.substr(start, colon - start));
    start = colon + 1;
  }
  return out;
}

}  // namespace

PluginNoteResult readPluginNote(const std::string& path, int expected) {
  File f(path);
  if (f.fd() < 0) {
    PluginNoteResult r;
    r.reason = std::string("cannot be opened: ") + std::strerror(errno);
    return r;
  }
  return readNote(f, expected);
}

PluginNoteResult readPluginNote(int fd, int expected) {
  File f(fd);
  return readNote(f, expected);
}

PluginDependencies readPluginDependencies(int fd) {
  PluginDependencies d;
  File f(fd);
  Sections sections;
  if (std::string why = readSections(f, sections); !why.empty()) {
    d.reason = why;
    return d;
  }
  for (const Elf64_Shdr& s : sections.headers) {
    if (s.sh_type != SHT_DYNAMIC) continue;
    if (s.sh_size > kMaxDynamicEntries * sizeof(Elf64_Dyn) || s.sh_link >= sections.headers.size()) {
      d.reason = "a damaged ELF file: its dynamic section";
      return d;
    }
    const Elf64_Shdr& strings = sections.headers[s.sh_link];
    if (strings.sh_type != SHT_STRTAB || strings.sh_size > kMaxNameTable) {
      d.reason = "a damaged ELF file: the string table of its dynamic section";
      return d;
    }
    std::vector<Elf64_Dyn> entries(s.sh_size / sizeof(Elf64_Dyn));
    std::vector<char> text(strings.sh_size);
    if (!f.read(s.sh_offset, entries.size() * sizeof(Elf64_Dyn), entries.data()) ||
        !f.read(strings.sh_offset, text.size(), text.data())) {
      d.reason = damaged("its dynamic section", f.size);
      return d;
    }
    auto stringAt = [&](std::uint64_t at, std::string& out) {
      if (at >= text.size()) return false;
      const std::size_t room = text.size() - at;
      if (strnlen(text.data() + at, room) == room) return false;
      out = text.data() + at;
      return true;
    };
    std::vector<std::string> rpath, runpath;
    for (const Elf64_Dyn& e : entries) {
      if (e.d_tag == DT_NULL) break;
      if (e.d_tag != DT_NEEDED && e.d_tag != DT_RUNPATH && e.d_tag != DT_RPATH) continue;
      std::string v;
      if (!stringAt(e.d_un.d_val, v)) {
        d.reason = "a damaged ELF file: a dynamic entry outside its string table";
        return d;
      }
      if (e.d_tag == DT_NEEDED)
        d.needed.push_back(v);
      else
        (e.d_tag == DT_RUNPATH ? runpath : rpath) = splitPath(v);
    }
    d.runpath = runpath.empty() ? rpath : runpath;
    return d;
  }
  return d;  // no dynamic section: nothing needed
}

}  // namespace singularis::framework
