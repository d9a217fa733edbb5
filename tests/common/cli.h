// Shared by the test suites that drive the occbench executable: running a
// shell command and capturing its output, quoting, and a temporary folder.
#pragma once

#include <stdlib.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace occ::test {

struct RunResult {
  int status = -1;  // exit status, 128 + signal when killed, -1 not started
  std::string out;  // stdout and stderr together
};

inline std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs `sh -c command` (stderr folded into stdout), at most timeout_s.
inline RunResult Shell(const std::string& command, int timeout_s = 600) {
  const std::string cmd = "timeout " + std::to_string(timeout_s) + " sh -c " +
                          Quote(command) + " 2>&1";
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1;
  return r;
}

#ifdef OCC_BINARY
// occbench ARGS (ARGS already quoted as the shell needs).
inline RunResult Occbench(const std::string& args, int timeout_s = 600) {
  return Shell(Quote(OCC_BINARY) + " " + args, timeout_s);
}
#endif

// The bytes of a file ("" when it cannot be read).
inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// A fresh folder under the system temp folder, removed afterwards.
class TempFolder {
 public:
  explicit TempFolder(const std::string& prefix = "occ_test") {
    std::string templ =
        (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    path_ = ::mkdtemp(buf.data());
  }
  ~TempFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace occ::test
