#include "dataset/atomic_io.h"

#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <vector>

#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

namespace {

Error IoFailure(const fs::path& path, const std::string& what, int err) {
  return Error(Error::Kind::kFailure, path.string(), "", what + ": " + std::strerror(err));
}

// mkdtemp on "base<suffix>XXXXXX".
fs::path MakeTempDir(const fs::path& base, const std::string& suffix) {
  std::string templ = base.string() + suffix + "XXXXXX";
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  if (::mkdtemp(buf.data()) == nullptr) {
    throw IoFailure(templ, "cannot create a temporary folder", errno);
  }
  return fs::path(buf.data());
}

bool Exists(const fs::path& path) {
  std::error_code ec;
  return fs::symlink_status(path, ec).type() != fs::file_type::not_found && !ec;
}

// rename(2) that refuses to replace an existing target where the system
// supports it.
int RenameNoReplace(const fs::path& from, const fs::path& to) {
#ifdef RENAME_NOREPLACE
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) {
    return 0;
  }
  if (errno != EINVAL && errno != ENOSYS) return -1;
#endif
  return ::rename(from.c_str(), to.c_str());
}

}  // namespace

namespace {

std::string SizeText(uint64_t bytes) {
  return bytes % kMiB == 0 ? std::to_string(bytes / kMiB) + " MiB"
                           : std::to_string(bytes) + " bytes";
}

Error TooLarge(const fs::path& path, const ReadLimit& limit) {
  return BadInput(path.string(), "",
                  std::string("larger than the limit of ") + SizeText(limit.max_bytes) + " for " +
                      limit.kind + " (README, Input limits)");
}

const char* NotAFileKind(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

std::string ReadFileBytes(const fs::path& path, const ReadLimit& limit) {
  // Opened without blocking: a named pipe that no process opens for
  // writing would block open() for ever (a FIFO put in a dataset). A pipe
  // is then waited on for a writer's first bytes (or its end) for at most
  // kPipeWaitMs, and read as before.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  struct stat pre;
  if (fd >= 0 && ::fstat(fd, &pre) == 0 && S_ISFIFO(pre.st_mode)) {
    constexpr int kPipeWaitMs = 10000;
    struct pollfd p = {fd, POLLIN, 0};
    int r;
    do {
      r = ::poll(&p, 1, kPipeWaitMs);
    } while (r < 0 && errno == EINTR);
    if (r == 0) {
      ::close(fd);
      throw BadInput(path.string(), "",
                     "a named pipe that no process wrote to within " +
                         std::to_string(kPipeWaitMs / 1000) + " s");
    }
  }
  if (fd >= 0) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  std::FILE* f = fd >= 0 ? ::fdopen(fd, "rb") : nullptr;
  if (f == nullptr && fd >= 0) ::close(fd);
  if (f == nullptr) {
    throw BadInput(path.string(), "",
                   std::string("cannot open for reading: ") + std::strerror(errno));
  }
  struct stat st;
  if (::fstat(::fileno(f), &st) != 0) {
    const int err = errno;
    std::fclose(f);
    throw BadInput(path.string(), "", std::string("cannot read: ") + std::strerror(err));
  }
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) {
    std::fclose(f);
    throw BadInput(path.string(), "",
                   std::string("expected a file, found ") + NotAFileKind(st.st_mode));
  }
  if (S_ISREG(st.st_mode) && static_cast<uint64_t>(st.st_size) > limit.max_bytes) {
    std::fclose(f);
    throw TooLarge(path, limit);
  }
  std::string out;
  if (S_ISREG(st.st_mode)) out.reserve(static_cast<size_t>(st.st_size));
  char buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) {
    if (out.size() + n > limit.max_bytes) {  // a pipe, or a growing file
      std::fclose(f);
      throw TooLarge(path, limit);
    }
    out.append(buf, n);
  }
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  std::fclose(f);
  if (failed) {
    throw BadInput(path.string(), "", std::string("read error: ") + std::strerror(err));
  }
  return out;
}

void WriteFile(const fs::path& path, std::string_view bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw IoFailure(path, "cannot open for writing", errno);
  const size_t written = std::fwrite(bytes.data(), 1, bytes.size(), f);
  const int write_err = errno;
  const int close_rc = std::fclose(f);
  const int close_err = errno;
  if (written != bytes.size()) throw IoFailure(path, "write error", write_err);
  if (close_rc != 0) throw IoFailure(path, "write error", close_err);
}

void WriteFileAtomic(const fs::path& path, std::string_view bytes) {
  static std::atomic<unsigned long> counter{0};
  const fs::path tmp =
      path.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  try {
    WriteFile(tmp, bytes);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::error_code ec;
    fs::remove(tmp, ec);
    throw IoFailure(path, "cannot rename the temporary file into place", err);
  }
}

void LinkOrCopyFile(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_hard_link(from, to, ec);
  if (!ec) return;
  // EXDEV (another file system), EPERM (FAT, some network mounts), EMLINK.
  fs::copy_file(from, to, fs::copy_options::none, ec);
  if (ec) {
    std::string why = ec.message();
    // libstdc++ reports a short sendfile() as EIO; a full disk is the usual
    // cause, and the message should say so.
    struct statvfs vfs;
    std::error_code size_ec;
    const uintmax_t need = fs::file_size(from, size_ec);
    if (::statvfs(to.parent_path().c_str(), &vfs) == 0 && !size_ec &&
        static_cast<uintmax_t>(vfs.f_bavail) * vfs.f_frsize < need) {
      why = std::strerror(ENOSPC);
    }
    std::error_code rm_ec;
    fs::remove(to, rm_ec);
    throw Error(Error::Kind::kFailure, to.string(), "",
                "cannot link or copy " + from.string() + ": " + why);
  }
}

namespace {

// Staging folders are "NAME.tmp-XXXXXX" with a lock file
// "NAME.tmp-XXXXXX.lock" beside them, created first and flock-held by the
// writing process for the folder's whole life. A lock file that nobody holds
// belongs to a killed writer: its folder and the lock file are removed.
constexpr char kStagingInfix[] = ".tmp-";
constexpr char kLockSuffix[] = ".lock";

// Opens and locks a fresh "base.tmp-XXXXXX.lock"; returns its fd and the
// staging folder's path (the lock's name less ".lock") in *staging.
int CreateStagingLock(const fs::path& base, fs::path* staging) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string templ = base.string() + kStagingInfix + "XXXXXX" + kLockSuffix;
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    const int fd = ::mkostemps(buf.data(), static_cast<int>(sizeof(kLockSuffix) - 1), O_CLOEXEC);
    if (fd < 0) throw IoFailure(templ, "cannot create a staging lock file", errno);
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {  // a cleaner took it first
      ::close(fd);
      continue;
    }
    // Still the file at that name (not unlinked by a cleaner meanwhile)?
    struct stat held, named;
    if (::fstat(fd, &held) != 0 || ::stat(buf.data(), &named) != 0 || held.st_ino != named.st_ino ||
        held.st_dev != named.st_dev) {
      ::close(fd);
      continue;
    }
    std::string lock(buf.data());
    fs::path dir = lock.substr(0, lock.size() - (sizeof(kLockSuffix) - 1));
    if (::mkdir(dir.c_str(), 0777) != 0) {
      const int err = errno;
      ::unlink(lock.c_str());
      ::close(fd);
      if (err == EEXIST) continue;
      throw IoFailure(dir, "cannot create a temporary folder", err);
    }
    *staging = dir;
    return fd;
  }
  throw Error(Error::Kind::kFailure, base.string(), "",
              "cannot create a staging folder (100 attempts)");
}

// Removes the staging folders of `target` whose lock no live process holds.
void RemoveStaleStaging(const fs::path& target) {
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = target.filename().string() + kStagingInfix;
  std::error_code ec;
  std::vector<fs::path> locks;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const size_t n = prefix.size() + 6 + sizeof(kLockSuffix) - 1;
    if (name.size() == n && name.compare(0, prefix.size(), prefix) == 0 &&
        name.compare(n - (sizeof(kLockSuffix) - 1), std::string::npos, kLockSuffix) == 0)
      locks.push_back(it->path());
  }
  for (const fs::path& lock : locks) {
    const int fd = ::open(lock.c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {  // nobody holds it: stale
      const std::string s = lock.string();
      fs::remove_all(s.substr(0, s.size() - (sizeof(kLockSuffix) - 1)), ec);
      ::unlink(lock.c_str());
    }
    ::close(fd);
  }
}

}  // namespace

StagedDirectory::StagedDirectory(fs::path target, bool force, std::string replace_marker)
    : target_(std::move(target)), force_(force), replace_marker_(std::move(replace_marker)) {
  if (!target_.has_filename() && target_ != target_.root_path()) {
    target_ = target_.parent_path();  // "out/" -> "out"
  }
  if (target_.empty() || !target_.has_filename() || target_.filename() == "." ||
      target_.filename() == "..") {
    throw BadInput(target_.string(), "", "expected an output folder path that names a folder");
  }
  if (Exists(target_)) {
    if (!force_) {
      throw BadInput(target_.string(), "",
                     "output folder already exists (pass --force to replace "
                     "it)");
    }
    CheckReplaceable();
  }
  const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) {
    throw Error(Error::Kind::kFailure, parent.string(), "",
                "cannot create the output's parent folder: " + ec.message());
  }
  RemoveStaleStaging(target_);
  lock_fd_ = CreateStagingLock(target_, &staging_);
}

StagedDirectory::~StagedDirectory() {
  if (!committed_ && !staging_.empty()) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
  if (lock_fd_ >= 0) {
    ::unlink((staging_.string() + kLockSuffix).c_str());
    ::close(lock_fd_);
  }
}

void StagedDirectory::CheckReplaceable() const {
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(target_, ec))) {
    throw BadInput(target_.string(), "", "exists and is not a folder; refusing to replace it");
  }
  const fs::path canonical = fs::weakly_canonical(target_, ec);
  const fs::path cwd = fs::current_path(ec);
  if (canonical == canonical.root_path()) {
    throw BadInput(target_.string(), "", "refusing to replace the root");
  }
  // Is canonical an ancestor of (or equal to) the current directory?
  auto c = canonical.begin();
  auto w = cwd.begin();
  while (c != canonical.end() && w != cwd.end() && *c == *w) ++c, ++w;
  if (c == canonical.end()) {
    throw BadInput(target_.string(), "",
                   "refusing to replace a folder that holds the current "
                   "directory");
  }
  if (!replace_marker_.empty() && !fs::is_empty(target_, ec) &&
      !Exists(target_ / replace_marker_)) {
    throw BadInput(target_.string(), "",
                   "exists and does not look like an earlier output (no " + replace_marker_ +
                       "); refusing to replace it");
  }
}

void StagedDirectory::Commit() {
  if (committed_) return;
  if (Exists(target_)) {
    if (!force_) {
      throw BadInput(target_.string(), "",
                     "output folder appeared while writing (pass --force to "
                     "replace it)");
    }
    CheckReplaceable();
    // rename(2) onto an empty folder replaces it: mkdtemp reserves a name.
    const fs::path aside = MakeTempDir(target_, ".old-");
    if (::rename(target_.c_str(), aside.c_str()) != 0) {
      const int err = errno;
      std::error_code ec;
      fs::remove(aside, ec);
      throw IoFailure(target_, "cannot move the old output aside", err);
    }
    if (RenameNoReplace(staging_, target_) != 0) {
      const int err = errno;
      ::rename(aside.c_str(), target_.c_str());
      throw IoFailure(target_, "cannot rename the new output into place", err);
    }
    committed_ = true;
    std::error_code ec;
    fs::remove_all(aside, ec);
    return;
  }
  if (RenameNoReplace(staging_, target_) != 0) {
    const int err = errno;
    if (err == EEXIST || err == ENOTEMPTY) {
      throw BadInput(target_.string(), "", "output folder appeared while writing");
    }
    throw IoFailure(target_, "cannot rename the new output into place", err);
  }
  committed_ = true;
}

}  // namespace occ
