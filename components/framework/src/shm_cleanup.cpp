#include "singularis/framework/shm_cleanup.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <ctime>
#include <string>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <regex>

namespace singularis::framework {
namespace {

namespace fs = std::filesystem;

// Whether some live process has the 16 low bits `pid16` (pid_max may exceed 65536).
bool liveProcessWithPid16(int pid16) {
  long pid_max = 4194304;
  std::ifstream in("/proc/sys/kernel/pid_max");
  in >> pid_max;
  for (long p = pid16; p <= pid_max; p += 65536) {
    if (p == 0) continue;
    if (::kill(static_cast<pid_t>(p), 0) != 0 && errno != EPERM) continue;
    // A zombie (killed, not yet reaped by its parent) holds no file: it is dead.
    std::ifstream stat("/proc/" + std::to_string(p) + "/stat");
    std::string line;
    std::getline(stat, line);
    const std::size_t paren = line.rfind(')');
    if (paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'Z') continue;
    return true;
  }
  return false;
}

// A file as /proc/locks names it: "MAJ:MIN:INODE", the device numbers in hex (an inode number
// alone is not enough: tmpfs inode numbers repeat across mounts).
std::string fileId(const struct stat& st) {
  char b[64];
  std::snprintf(b, sizeof b, "%02x:%02x:%lu", ::major(st.st_dev), ::minor(st.st_dev),
                static_cast<unsigned long>(st.st_ino));
  return b;
}

// Whether someone holds a flock on `path`, read from /proc/locks (never by taking the lock: a
// momentary lock of ours could make a live Fast DDS participant's own non-blocking lock fail).
// False if it cannot be opened: nothing to protect.
bool locked(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  std::ifstream locks("/proc/locks");
  std::string line;
  while (std::getline(locks, line)) {
    // "1: FLOCK  ADVISORY  WRITE 1234 00:2d:5678 0 EOF" (a blocked waiter's line has "->")
    std::istringstream f(line);
    std::string n, kind, advisory, mode, dev;
    long pid = 0;
    if (!(f >> n >> kind) || kind == "->" || kind != "FLOCK" || !(f >> advisory >> mode >> pid >> dev)) continue;
    if (dev == fileId(st)) return true;
  }
  return false;
}

}  // namespace

int dataSharingOwnerPid16(const std::string& name) {
  static const std::regex re("^fast_datasharing_([0-9a-f]{2}\\.){11}[0-9a-f]{2}_.*");
  if (!std::regex_match(name, re)) return -1;
  const std::size_t at = std::string("fast_datasharing_").size();
  const auto byte = [&](int i) { return std::stoi(name.substr(at + 3 * static_cast<std::size_t>(i), 2), nullptr, 16); };
  return byte(4) | (byte(5) << 8);
}

std::vector<std::string> removeShmOfDeadProcess(pid_t pid, std::chrono::system_clock::time_point started,
                                                const std::string& shm_dir) {
  std::vector<std::string> removed;
  std::error_code ec;
  const int pid16 = static_cast<int>(pid & 0xffff);
  const bool ambiguous = liveProcessWithPid16(pid16);
  static const std::regex segment_lock("^fastrtps_[0-9a-f]{16}_el$");
  const auto now = std::chrono::system_clock::now();
  const auto since = std::chrono::system_clock::to_time_t(started) - 1;
  const auto settled = std::chrono::system_clock::to_time_t(now) - 1;
  auto remove = [&](const fs::path& p) {
    if (fs::remove(p, ec)) removed.push_back(p.filename().string());
  };
  std::vector<fs::path> locks;
  for (const fs::directory_entry& e : fs::directory_iterator(shm_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!ambiguous && dataSharingOwnerPid16(name) == pid16) {
      remove(e.path());
    } else if (std::regex_match(name, segment_lock)) {
      locks.push_back(e.path());
    }
  }
  for (const fs::path& lock : locks) {
    struct stat st {};
    if (::stat(lock.c_str(), &st) != 0 || st.st_mtime < since || st.st_mtime > settled) continue;
    if (locked(lock.string())) continue;
    const std::string s = lock.string();
    remove(fs::path(s.substr(0, s.size() - 3)));  // the segment, then its lock
    remove(lock);
  }
  return removed;
}

std::vector<std::string> removeStaleShm(const std::string& shm_dir, double settle_s) {
  std::vector<std::string> removed;
  std::error_code ec;
  static const std::regex segment("^fastrtps_[0-9a-f]{16}$");
  static const std::regex port("^fastrtps_port[0-9]{1,5}$");
  struct timespec now {};
  ::clock_gettime(CLOCK_REALTIME, &now);
  const double settled = static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec) - settle_s;
  const auto old_enough = [&](const fs::path& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 &&
           static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * static_cast<double>(st.st_mtim.tv_nsec) < settled;
  };
  const auto old_enough_by = [&](const fs::path& p, double s) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && static_cast<double>(st.st_mtim.tv_sec) +
                                                  1e-9 * static_cast<double>(st.st_mtim.tv_nsec) <
                                              settled + settle_s - s;
  };
  const auto remove = [&](const fs::path& p) {
    if (fs::remove(p, ec)) removed.push_back(p.filename().string());
  };
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(shm_dir, ec)) names.push_back(e.path().filename().string());
  const fs::path dir(shm_dir);
  const auto exists = [&](const std::string& n) { return fs::exists(dir / n, ec); };
  std::map<int, bool> live;  // by 16 low pid bits
  for (const std::string& n : names) {
    const fs::path p = dir / n;
    if (const int pid16 = dataSharingOwnerPid16(n); pid16 >= 0) {
      auto it = live.find(pid16);
      if (it == live.end()) it = live.emplace(pid16, liveProcessWithPid16(pid16)).first;
      if (!it->second) remove(p);  // (no age: a new segment's owner is alive)
    } else if (std::regex_match(n, segment)) {
      const fs::path lock = dir / (n + "_el");
      if (exists(n + "_el") && old_enough(lock) && !locked(lock.string())) {
        remove(p);
        remove(lock);
      }
    } else if (std::regex_match(n, port)) {
      bool in_use = false;
      for (const char* suffix : {"_el", "_sl"}) {
        const fs::path lock = dir / (n + suffix);
        if (!exists(n + suffix)) continue;
        in_use = in_use || !old_enough(lock) || locked(lock.string());
      }
      // A port without any lock file is left alone: a live listener's port can be in that state
      // (removing it cut running deployments off from the processes that start after: the switch
      // clients of plugin_guard.cli and topic list found nothing in the full suite), so only a
      // port whose lock files exist and nobody holds is stale.
      bool any_lock = false;
      for (const char* suffix : {"_el", "_sl"}) any_lock = any_lock || exists(n + suffix);
      if (in_use || !old_enough(p) || !any_lock) continue;
      remove(p);
      remove(dir / (n + "_el"));
      remove(dir / (n + "_sl"));
      remove(dir / ("sem." + n + "_mutex"));
    }
  }
  return removed;
}

std::vector<std::string> removeShmBeforeForcedExit(const std::string& shm_dir) {
  std::vector<std::string> removed;
  std::error_code ec;
  const pid_t self = ::getpid();
  const int pid16 = static_cast<int>(self & 0xffff);
  // Another live process with our 16 low bits (pid_max > 65536): the names cannot tell us apart.
  bool ambiguous = false;
  {
    long pid_max = 4194304;
    std::ifstream in("/proc/sys/kernel/pid_max");
    in >> pid_max;
    for (long p = pid16; p <= pid_max && !ambiguous; p += 65536)
      if (p != 0 && p != self && (::kill(static_cast<pid_t>(p), 0) == 0 || errno == EPERM)) ambiguous = true;
  }
  // The inodes this process holds an exclusive flock on ("1: FLOCK  ADVISORY  WRITE 1234 00:2d:5678 0 EOF").
  std::set<std::string> held;  // fileId()s
  {
    std::ifstream locks("/proc/locks");
    std::string line;
    while (std::getline(locks, line)) {
      std::istringstream f(line);
      std::string n, kind, advisory, mode, dev;
      long pid = 0;
      if (!(f >> n >> kind >> advisory >> mode >> pid >> dev) || kind != "FLOCK" || mode != "WRITE" || pid != self)
        continue;
      held.insert(dev);
    }
  }
  static const std::regex own_lock("^fastrtps_([0-9a-f]{16}|port[0-9]{1,5})_el$");
  const fs::path dir(shm_dir);
  const auto remove = [&](const fs::path& p) {
    if (fs::remove(p, ec)) removed.push_back(p.filename().string());
  };
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(shm_dir, ec)) names.push_back(e.path().filename().string());
  for (const std::string& n : names) {
    if (!ambiguous && dataSharingOwnerPid16(n) == pid16) {
      remove(dir / n);
      continue;
    }
    struct stat st {};
    if (!std::regex_match(n, own_lock) || ::stat((dir / n).c_str(), &st) != 0 || held.count(fileId(st)) == 0) continue;
    const std::string base = n.substr(0, n.size() - 3);
    remove(dir / base);
    remove(dir / n);
    if (base.rfind("fastrtps_port", 0) == 0) remove(dir / ("sem." + base + "_mutex"));
  }
  for (std::string& n : removeStaleShm(shm_dir)) removed.push_back(std::move(n));
  return removed;
}

}  // namespace singularis::framework
