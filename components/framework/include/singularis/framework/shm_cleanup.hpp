// Removing the shared-memory files that a dead process left behind (Fast DDS, in /dev/shm).
//
// A process killed with SIGKILL cannot remove what Fast DDS made for it; two kinds of files stay:
//   * data-sharing segments "fast_datasharing_<GUID prefix>_<entity id>", one per data-sharing
//     writer and reader. The prefix is the participant's, and Fast DDS 2.x writes the 16 low bits of
//     the process id into its bytes 4 and 5 (little endian, GuidUtils): the name says whose it is.
//   * SHM-transport segments "fastrtps_<16 hex digits>" with their lock file "..._el", on which the
//     live owner holds an exclusive flock (Fast DDS's RobustExclusiveLock): `fastdds shm clean`
//     removes a segment whose lock nobody holds.
// removeShmOfDeadProcess() removes the data-sharing segments whose prefix names `pid`, unless a
// live process has the same 16 low bits (then the name cannot tell them apart and nothing is
// removed), and the SHM-transport segments made while the process lived whose lock nobody holds
// (and that are older than a second: a segment being made is locked right after its lock file).
// A live process's files are never removed. The SHM transport's port files ("fastrtps_port<N>")
// are left: they are shared by every participant of the domain and Fast DDS re-opens a stale one.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace singularis::framework {

// `pid`: the process, already reaped; `started`: when it was started. Returns the names removed.
std::vector<std::string> removeShmOfDeadProcess(pid_t pid, std::chrono::system_clock::time_point started,
                                                const std::string& shm_dir = "/dev/shm");

// The process id (16 low bits) in a data-sharing segment's name, or -1 if it is not one.
int dataSharingOwnerPid16(const std::string& file_name);

}  // namespace singularis::framework
