// Running a program as a child process with its output in a log file (the
// sweep runs each of its steps as an `occbench` command).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace occ {

struct ProcessResult {
  int exit_status = 0;  // the exit status, or 128 + signal when killed
  double seconds = 0;
};

// Runs exe with argv (argv[0] excluded) and the caller's environment, stdin
// from /dev/null, stdout and stderr appended to log (created or truncated).
// Failure (occ::Error kFailure) when the program cannot be started.
ProcessResult RunProcess(const std::string& exe, const std::vector<std::string>& argv,
                         const std::filesystem::path& log);

// The last `lines` lines of a text file ("" when it cannot be read).
std::string TailOfFile(const std::filesystem::path& path, int lines);

}  // namespace occ
