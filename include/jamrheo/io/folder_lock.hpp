#pragma once
// An advisory lock on an output folder, so that two runs never write the same study. The lock
// is flock(2) on <folder>/.lock: the kernel drops it when the last process holding the open
// file ends (worker processes forked by the holder keep it while they still write), so a run
// that crashed never leaves the folder locked. The file names the holder: "pid host".
#include <string>

namespace jamrheo::io {

class FolderLock {
 public:
  /// Takes the lock or throws FileError naming the holder's pid and host.
  explicit FolderLock(const std::string& folder);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  /// The lock file.
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace jamrheo::io
