// The one CLI runner of the test suites that drive the occbench executable
// (or any other command): running a shell command and capturing its output,
// quoting, reading a file back. The temporary folder is temp_folder.h's,
// the shared tiny dataset tiny_dataset.h's.
//
// Timeout policy: every command runs under `timeout`, so that a hang fails
// its test with status 124 instead of stalling ctest. The bound is a hang
// guard, not a speed check: kTimeoutS, far past any command of the suites on
// a loaded two-core machine. A test passes a shorter bound only where how
// long a command may take is part of what it checks (each test model through
// `mvee`, hostile inputs), and says so where it does.
#pragma once

#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/common/temp_folder.h"

namespace occ::test {

inline constexpr int kTimeoutS = 600;

// Where a command's stderr goes: into RunResult::out with its stdout, or
// into RunResult::err on its own (for tests that check what each stream
// holds).
enum class Stderr { kWithStdout, kApart };

struct RunResult {
  int status = -1;  // exit status, 128 + signal when killed, -1 not started
  std::string out;  // stdout (and stderr, with Stderr::kWithStdout)
  std::string err;  // stderr, with Stderr::kApart
};

inline std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The bytes of a file ("" when it cannot be read).
inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// Runs `sh -c command`, at most timeout_s seconds.
inline RunResult Shell(const std::string& command, int timeout_s = kTimeoutS,
                       Stderr stderr_to = Stderr::kWithStdout) {
  RunResult r;
  std::string err_file;
  if (stderr_to == Stderr::kApart) {
    std::string templ = (std::filesystem::temp_directory_path() / "occ_stderr_XXXXXX").string();
    const int fd = ::mkstemp(templ.data());
    if (fd < 0) return r;
    ::close(fd);
    err_file = templ;
  }
  const std::string cmd = "timeout " + std::to_string(timeout_s) + " sh -c " + Quote(command) +
                          (err_file.empty() ? " 2>&1" : " 2>" + Quote(err_file));
  FILE* p = popen(cmd.c_str(), "r");
  if (p != nullptr) {
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1;
  }
  if (!err_file.empty()) {
    r.err = ReadText(err_file);
    std::error_code ec;
    std::filesystem::remove(err_file, ec);
  }
  return r;
}

#ifdef OCC_BINARY
// occbench ARGS (ARGS already quoted as the shell needs).
inline RunResult Occbench(const std::string& args, int timeout_s = kTimeoutS,
                          Stderr stderr_to = Stderr::kWithStdout) {
  return Shell(Quote(OCC_BINARY) + " " + args, timeout_s, stderr_to);
}
#endif

}  // namespace occ::test
