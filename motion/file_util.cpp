#include "motion/file_util.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include "motion/error.h"
#include "motion/temp_cleanup.h"

namespace ainb::motion {

std::string ReadFileBytes(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, std::string("cannot open for reading (") + std::strerror(errno) + ")");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw FileError(path, "read error");
  return bytes;
}

namespace {

// "<name>.tmp-<pid>-<n>": the temp files WriteFileAtomic makes beside a target.
const char* const kTempInfix = ".tmp-";

// Removes temp files of `target` left by processes that no longer run (a
// write killed with -9 cannot clean up after itself; the next write to the
// same target does).
void RemoveStaleTemps(const std::filesystem::path& dir, const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string prefix = name + kTempInfix;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = n.substr(prefix.size());
    const size_t dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos || rest.find_first_not_of("0123456789-") != std::string::npos) continue;
    const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
    if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running (or not ours to judge)
    fs::remove(it->path(), ec);
  }
}

// The temp files being written, for the signal handler: fixed slots (no
// allocation in the handler), claimed with a lock-free flag so writer
// threads don't collide. A path that doesn't fit or finds no free slot is
// simply not cleaned up on a signal (the next write removes it).
constexpr int kTempSlots = 32;
constexpr size_t kTempPathMax = 4096;
struct TempSlot {
  std::atomic<int> state{0};  // 0 free, 1 being filled, 2 registered
  char path[kTempPathMax];
};
TempSlot g_temp_slots[kTempSlots];
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler reads the slots");

int RegisterTemp(const std::string& path) {
  if (path.size() >= kTempPathMax) return -1;
  for (int i = 0; i < kTempSlots; ++i) {
    int expected = 0;
    if (!g_temp_slots[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_temp_slots[i].path, path.c_str(), path.size() + 1);
    g_temp_slots[i].state.store(2);
    return i;
  }
  return -1;
}

void UnregisterTemp(int slot) {
  if (slot >= 0) g_temp_slots[slot].state.store(0);
}

// Unregisters its slot however WriteFileAtomic leaves.
struct TempRegistration {
  int slot;
  ~TempRegistration() { UnregisterTemp(slot); }
};

extern "C" void RemoveTempsAndReraise(int sig) {
  for (TempSlot& t : g_temp_slots)
    if (t.state.load() == 2) ::unlink(t.path);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

}  // namespace

void RemoveTempFilesOnSignals() {
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction sa {};
    sa.sa_handler = RemoveTempsAndReraise;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    ::sigaction(sig, &sa, nullptr);
  }
}

int TempFilesInFlight() {
  int n = 0;
  for (const TempSlot& t : g_temp_slots) n += t.state.load() == 2;
  return n;
}

void WriteFileAtomic(const std::string& path, const std::string& bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // Through a symbolic link, the file it points to is replaced, not the link.
  const fs::path target = fs::is_symlink(path, ec) ? fs::weakly_canonical(path, ec) : fs::path(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) throw FileError(path, "cannot write: folder '" + dir.string() + "' does not exist");
  RemoveStaleTemps(dir, target.filename().string());
  static unsigned counter = 0;
  std::random_device rd;
  const std::string tmp = target.string() + kTempInfix + std::to_string(::getpid()) + "-" +
                          std::to_string((rd() + counter++) % 1000000);
  const TempRegistration registration{RegisterTemp(tmp)};
  // An existing file keeps its permissions; a new one gets 0666 & ~umask.
  struct stat st {};
  const bool existed = ::stat(target.c_str(), &st) == 0;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, existed ? (st.st_mode & 07777) : 0666);
  if (fd < 0) throw FileError(path, std::string("cannot write (") + std::strerror(errno) + ")");
  auto fail = [&](const std::string& what) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    throw FileError(path, what + " (" + why + ")");
  };
  if (existed && ::fchmod(fd, st.st_mode & 07777) != 0) fail("cannot keep the file's mode");
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write failed");
    done += static_cast<size_t>(n);
  }
  // On disk before the rename, so a crash leaves the old file or the new one.
  if (::fsync(fd) != 0) fail("write failed");
  if (::close(fd) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw FileError(path, "write failed (" + why + ")");
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw FileError(path, "cannot replace file (" + why + ")");
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // the rename itself
    ::close(dfd);
  }
}

std::string FileExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace ainb::motion
