#include "jamrheo/io/folder_lock.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "jamrheo/core/error.hpp"

namespace jamrheo::io {

namespace {
std::string read_holder(int fd) {
  char buf[256] = {};
  const auto n = ::pread(fd, buf, sizeof(buf) - 1, 0);
  std::string s(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}
}  // namespace

FolderLock::FolderLock(const std::string& folder) : path_(folder + "/.lock") {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw FileError(fmt::format("{}: cannot open the lock file ({})", path_, std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string holder = read_holder(fd_);
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      std::string pid = holder, host = "unknown host";
      if (const auto sp = holder.find(' '); sp != std::string::npos) {
        pid = holder.substr(0, sp);
        host = holder.substr(sp + 1);
      }
      throw FileError(
          fmt::format("{}: another run is writing this folder (pid {} on {}, or worker processes it started, "
                      "which finish their samples even when it was killed; lock {}); wait for it to end or choose "
                      "another output folder",
                      folder, pid.empty() ? "unknown" : pid, host, path_));
    }
    throw FileError(fmt::format("{}: cannot lock ({})", path_, std::strerror(err)));
  }
  char host[256] = {};
  if (::gethostname(host, sizeof(host) - 1) != 0) std::strcpy(host, "unknown host");
  const std::string me = fmt::format("{} {}\n", ::getpid(), host);
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
    // The lock holds without the note; only the message of a refused second run loses its holder.
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace jamrheo::io
