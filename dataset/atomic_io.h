// Whole-file reading and writing, and outputs that appear whole or not at all
// (SPEC section 4).
//
// Single files: WriteFileAtomic writes "PATH.tmp.<pid>.<n>" and renames it
// over PATH, so a reader sees the old file or the whole new one. Folders: a
// StagedDirectory is written beside its target as "NAME.tmp-XXXXXX" and
// renamed into place by Commit(); if it is destroyed uncommitted (an
// exception, an early return) the staging folder is removed and the target
// is untouched. Files inside a staging folder need no rename of their own:
// use WriteFile.
//
// Errors: occ::Error, kBadInput for inputs the user named (an unreadable
// file, an existing output folder without force), kFailure for I/O failures
// while writing. A kill signal may leave a "*.tmp-*" folder behind, never a
// half-written target; the next StagedDirectory of the same target removes
// it. Each staging folder "NAME.tmp-XXXXXX" has a lock file
// "NAME.tmp-XXXXXX.lock" beside it, flock-held by its writer while it lives:
// one that no process holds (its writer was killed) marks a stale folder.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace occ {

// The most bytes read from one input file of a kind (README, Input limits),
// and the kind's name for the message.
struct ReadLimit {
  uint64_t max_bytes;
  const char* kind;
};
inline constexpr uint64_t kMiB = uint64_t{1} << 20;
inline constexpr ReadLimit kAnyFileLimit{1024 * kMiB, "an input file"};
inline constexpr ReadLimit kConfigFileLimit{16 * kMiB, "a config file"};
inline constexpr ReadLimit kMethodFileLimit{256 * kMiB, "a detections or estimates file"};
inline constexpr ReadLimit kResultFileLimit{64 * kMiB, "a result file"};

// The whole file. BadInput naming the file when it cannot be read, when it is
// larger than limit.max_bytes, or when it is neither a regular file nor a
// pipe (a FIFO or `<(...)` is read up to the limit; a device such as
// /dev/zero, a folder or a socket is refused before reading).
std::string ReadFileBytes(const std::filesystem::path& path,
                          const ReadLimit& limit = kAnyFileLimit);

// Creates or truncates path and writes bytes (no rename). Failure on error.
void WriteFile(const std::filesystem::path& path, std::string_view bytes);

// Writes to a unique temporary sibling, then renames it over path.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view bytes);

// A second name for the file `from` at `to`, which must not exist: a hard
// link where the file system allows one, else a copy of the bytes (never a
// symbolic link, which zip archives and copies to other systems do not keep).
// Either way `to` is a regular file with from's bytes. Like WriteFile, for a
// path inside a staging folder. Failure naming both paths on error.
void LinkOrCopyFile(const std::filesystem::path& from, const std::filesystem::path& to);

class StagedDirectory {
 public:
  // Refuses an existing target unless force (BadInput naming the target).
  // With force the target must be a folder, must not be "/" or hold the
  // current directory, and, when replace_marker is not empty and the folder
  // is not empty, must contain a file of that name (so that --force cannot
  // wipe a folder that is not an earlier output). Creates the target's
  // parent folders and the staging folder.
  StagedDirectory(std::filesystem::path target, bool force, std::string replace_marker = "");
  ~StagedDirectory();

  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  // Where to write the contents.
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  bool committed() const { return committed_; }

  // Renames the staging folder to the target. An existing target (force) is
  // first moved aside, then deleted once the new folder is in place; if the
  // final rename fails the old target is moved back.
  void Commit();

 private:
  void CheckReplaceable() const;

  std::filesystem::path target_;
  std::filesystem::path staging_;
  bool force_;
  std::string replace_marker_;
  bool committed_ = false;
  int lock_fd_ = -1;  // flock-held "staging_.lock"
};

}  // namespace occ
