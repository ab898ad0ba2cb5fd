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

// Everything in `shm_dir` that dead processes left, whoever they were (what a process started on
// its own, `deploy --process`, does at its start and at its exit, so that a peer killed with
// SIGKILL leaves nothing once another process of the deployment has started or stopped), as
// `fastdds shm clean` does (Fast DDS 2.9, tools/fastdds/shm/clean.py) and beyond it:
//   * SHM-transport segments "fastrtps_<16 hex>" whose lock "..._el" nobody holds;
//   * SHM-transport ports "fastrtps_port<N>" whose locks "..._el" and "..._sl" nobody holds (the
//     port's listeners hold them: Fast DDS's RobustExclusiveLock and RobustSharedLock), or that
//     have none left (a listener closed it cleanly while a dead writer kept it referenced), with
//     their locks and their mutex "sem.fastrtps_port<N>_mutex" (a lockless port only when older
//     than a second);
//   * data-sharing segments whose owner, the 16 low bits of a process id in their name, is no
//     live process (then no process of this PID namespace has those bits; a zombie is dead).
// An SHM-transport file younger than `settle_s` (being made: a lock is taken right after its file
// is made) is left, and so is every file of a live process. Whether a lock is held is read from
// /proc/locks, never tested by taking it. Returns the names removed. (A process in another
// PID namespace with the same /dev/shm looks dead: containers have their own /dev/shm.)
std::vector<std::string> removeStaleShm(const std::string& shm_dir = "/dev/shm", double settle_s = 0.2);

// What a process must do before it exits without cleanup (std::_Exit: a stop that does not come,
// Fast DDS throwing from one of its threads), when Fast DDS cannot remove its files and no peer
// may be left to: removes this process's own files (its data-sharing segments, by its process id,
// unless another live process has the same 16 low bits; the SHM-transport segments and ports whose
// exclusive lock it holds, read from /proc/locks; never a port it only shares), then
// removeStaleShm's. Returns the names removed.
std::vector<std::string> removeShmBeforeForcedExit(const std::string& shm_dir = "/dev/shm");

// The process id (16 low bits) in a data-sharing segment's name, or -1 if it is not one.
int dataSharingOwnerPid16(const std::string& file_name);

}  // namespace singularis::framework
