#include "cluster/slurm.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "dataset/atomic_io.h"
#include "util/error.h"

namespace occ::cluster {
namespace fs = std::filesystem;

namespace {

fs::path Abs(const fs::path& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  return (ec ? p : a).lexically_normal();
}

// Paths go into "#SBATCH" lines unquoted: refuse what sbatch would split or
// expand (%a and friends are sbatch's filename patterns).
void CheckSbatchPath(const fs::path& p, const std::string& field) {
  const std::string s = p.string();
  for (char c : s)
    if (std::isspace(static_cast<unsigned char>(c)) || c == '%' || c == '"' || c == '\'' ||
        c == '\\')
      throw BadInput(s, field,
                     "expected a path without spaces, quotes, backslashes or '%' (sbatch "
                     "takes it in a #SBATCH line)");
}

void CheckToken(const std::string& value, const std::string& field, const std::string& allowed,
                const std::string& expected) {
  for (char c : value)
    if (!std::isalnum(static_cast<unsigned char>(c)) && allowed.find(c) == std::string::npos)
      throw BadInput("", field, "expected " + expected + ", got '" + value + "'");
}

std::string JobName(const std::string& name) {
  std::string out;
  for (char c : name)
    out +=
        std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' ? c : '_';
  return out.empty() ? "occbench" : out;
}

std::vector<int> RunIndices(const ArrayJob& job) {
  std::vector<int> run = job.run;
  if (run.empty())
    for (int i = 0; i < static_cast<int>(job.commands.size()); ++i) run.push_back(i);
  std::sort(run.begin(), run.end());
  run.erase(std::unique(run.begin(), run.end()), run.end());
  return run;
}

void Validate(const ArrayJob& job) {
  if (job.commands.empty()) throw BadInput("", "commands", "expected at least one task command");
  for (size_t i = 0; i < job.commands.size(); ++i)
    if (job.commands[i].find_first_not_of(" \t\n") == std::string::npos)
      throw BadInput("", "commands[" + std::to_string(i) + "]", "expected a command, got ''");
  for (int i : job.run)
    if (i < 0 || i >= static_cast<int>(job.commands.size()))
      throw BadInput("", "run",
                     "task index " + std::to_string(i) + " has no command (0.." +
                         std::to_string(job.commands.size() - 1) + ")");
  if (job.work_dir.empty()) throw BadInput("", "work_dir", "expected a work folder");
  CheckSbatchPath(Abs(job.work_dir), "work folder");
  if (!job.chdir.empty()) CheckSbatchPath(Abs(job.chdir), "working folder");
  CheckToken(job.partition, "--partition", "_-.,", "a partition name (letters, digits, _-.,)");
  CheckToken(job.time_limit, "--time", ":-", "a Slurm time limit such as 30, 2:00:00 or 1-0");
  for (const std::string& o : job.sbatch_options)
    if (o.find('\n') != std::string::npos || o.compare(0, 1, "-") != 0)
      throw BadInput("", "sbatch option", "expected one option such as --mem=8G, got '" + o + "'");
}

bool IsActive(const std::string& state) {
  static const std::set<std::string> kActive = {
      "PENDING",      "RUNNING",     "CONFIGURING",   "COMPLETING",   "SUSPENDED",
      "REQUEUED",     "RESIZING",    "SIGNALING",     "STAGE_OUT",    "STOPPED",
      "REQUEUE_HOLD", "REQUEUE_FED", "RESV_DEL_HOLD", "SPECIAL_EXIT", "POWER_UP_NODE"};
  return kActive.count(state) > 0;
}

bool ProgressOnTerminal(bool wanted) {
  if (!wanted || !isatty(STDERR_FILENO)) return false;
  const char* ci = std::getenv("CI");
  return ci == nullptr || *ci == '\0';
}

std::optional<int> ReadExitMarker(const fs::path& p) {
  FILE* f = std::fopen(p.c_str(), "r");
  if (!f) return std::nullopt;
  int v = -1;
  const int n = std::fscanf(f, "%d", &v);
  std::fclose(f);
  if (n != 1) return std::nullopt;
  return v;
}

}  // namespace

fs::path ScriptPath(const ArrayJob& job) { return Abs(job.work_dir) / "job.sbatch"; }
fs::path LogPath(const ArrayJob& job, int index) {
  return Abs(job.work_dir) / "logs" / ("task-" + std::to_string(index) + ".log");
}
fs::path StartedMarkerPath(const ArrayJob& job, int index) {
  return Abs(job.work_dir) / "status" / ("task-" + std::to_string(index) + ".started");
}
fs::path ExitMarkerPath(const ArrayJob& job, int index) {
  return Abs(job.work_dir) / "status" / ("task-" + std::to_string(index) + ".exit");
}

std::string ShellQuote(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789_-./=:,+@%") == std::string::npos)
    return word;
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string ArrayRange(std::vector<int> indices) {
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  std::string out;
  for (size_t k = 0; k < indices.size();) {
    size_t e = k;
    while (e + 1 < indices.size() && indices[e + 1] == indices[e] + 1) ++e;
    if (!out.empty()) out += ",";
    out += std::to_string(indices[k]);
    if (e > k) out += "-" + std::to_string(indices[e]);
    k = e + 1;
  }
  return out;
}

std::string SbatchScript(const ArrayJob& job) {
  Validate(job);
  const std::vector<int> run = RunIndices(job);
  const fs::path work = Abs(job.work_dir);
  const fs::path chdir = job.chdir.empty() ? fs::current_path() : Abs(job.chdir);
  CheckSbatchPath(chdir, "working folder");
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Slurm array job '" << JobName(job.name)
    << "' written by occbench: " << job.commands.size() << " task"
    << (job.commands.size() == 1 ? "" : "s") << ", one per array index; this submission runs "
    << run.size() << ".\n"
    << "# Log of task I: " << (work / "logs").string() << "/task-I.log; when its command\n"
    << "# ends, " << (work / "status").string() << "/task-I.exit holds its exit status.\n"
    << "#SBATCH --job-name=" << JobName(job.name) << "\n"
    << "#SBATCH --array=" << ArrayRange(run) << "\n"
    << "#SBATCH --output=" << (work / "logs").string() << "/task-%a.log\n";
  if (!job.partition.empty()) s << "#SBATCH --partition=" << job.partition << "\n";
  if (!job.time_limit.empty()) s << "#SBATCH --time=" << job.time_limit << "\n";
  if (job.cpus_per_task > 0) s << "#SBATCH --cpus-per-task=" << job.cpus_per_task << "\n";
  s << "#SBATCH --chdir=" << chdir.string() << "\n"
    << "#SBATCH --export=ALL\n";
  for (const std::string& o : job.sbatch_options) s << "#SBATCH " << o << "\n";
  s << "set -u\n"
    << "task=${SLURM_ARRAY_TASK_ID:?not run as a Slurm array task}\n"
    << "status_dir=" << ShellQuote((work / "status").string()) << "\n"
    << "printf '%s %s\\n' \"$(hostname)\" \"$(date -u +%Y-%m-%dT%H:%M:%SZ)\" "
       ">\"$status_dir/task-$task.started\"\n"
    << "case \"$task\" in\n";
  for (int i : run) {
    const std::string& c = job.commands[i];
    // One-line commands indented; others as given (here-documents stay intact).
    if (c.find('\n') == std::string::npos)
      s << "  " << i << ") (\n    " << c << "\n  ) ;;\n";
    else
      s << "  " << i << ") (\n" << c << "\n) ;;\n";
  }
  s << "  *) echo \"occbench: no command for array task $task\" >&2; (exit 2) ;;\n"
    << "esac\n"
    << "status=$?\n"
    << "printf '%d\\n' \"$status\" >\"$status_dir/task-$task.exit.tmp\" &&\n"
    << "  mv -f \"$status_dir/task-$task.exit.tmp\" \"$status_dir/task-$task.exit\"\n"
    << "exit \"$status\"\n";
  return s.str();
}

CommandOutput RunCommand(const std::vector<std::string>& argv) {
  CommandOutput r;
  int fds[2];
  if (argv.empty() || pipe(fds) != 0) {
    r.exit_status = 127;
    return r;
  }
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    r.exit_status = 127;
    r.output = std::string("fork: ") + std::strerror(errno);
    return r;
  }
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    const std::string msg = argv[0] + ": " + std::strerror(errno) + "\n";
    if (write(STDERR_FILENO, msg.data(), msg.size()) < 0) {
    }
    _exit(127);
  }
  close(fds[1]);
  char buf[4096];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) != 0) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    r.output.append(buf, static_cast<size_t>(n));
  }
  close(fds[0]);
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  r.exit_status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

std::string TaskResult::Describe() const {
  const std::string head = "task " + std::to_string(index) + ": ";
  const std::string log_text = "log: " + log.string();
  const std::string seen = last_state.empty() ? "" : "squeue: " + last_state + "; ";
  switch (state) {
    case State::kDone:
      return head + "done (" + log_text + ")";
    case State::kFailed:
      return head + "failed with exit status " + std::to_string(exit_status) + " (" + log_text +
             ")";
    case State::kUnfinished:
      break;
  }
  if (started)
    return head +
           "killed before its command ended (cancelled, out of time or memory, node failure; " +
           seen + log_text + ")";
  return head + "never ran (" + seen + "cancelled before it started?" +
         (fs::exists(log) ? "; " + log_text : "") + ")";
}

bool ArrayResult::ok() const { return failed().empty(); }

std::vector<const TaskResult*> ArrayResult::failed() const {
  std::vector<const TaskResult*> out;
  for (const TaskResult& t : tasks)
    if (t.state != TaskResult::State::kDone) out.push_back(&t);
  return out;
}

std::string Submit(const ArrayJob& job, const LaunchOptions& options) {
  const std::string script = SbatchScript(job);
  const fs::path work = Abs(job.work_dir);
  std::error_code ec;
  fs::create_directories(work / "logs", ec);
  if (!ec) fs::create_directories(work / "status", ec);
  if (ec) throw Failure("cannot create the work folder " + work.string() + ": " + ec.message());
  for (int i : RunIndices(job)) {
    fs::remove(LogPath(job, i), ec);
    fs::remove(StartedMarkerPath(job, i), ec);
    fs::remove(ExitMarkerPath(job, i), ec);
  }
  WriteFileAtomic(ScriptPath(job), script);
  const CommandOutput out = RunCommand({options.sbatch, "--parsable", ScriptPath(job).string()});
  std::string text = out.output;
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  if (out.exit_status == 127)
    throw Failure(options.sbatch +
                  " not found: submit from a host with the Slurm client commands (" + text + ")");
  if (out.exit_status != 0)
    throw Failure(options.sbatch + " failed (exit status " + std::to_string(out.exit_status) +
                  ") for " + ScriptPath(job).string() + ": " + text);
  // The job id is the last line (warnings may come first): "ID" or "ID;cluster".
  const size_t nl = text.find_last_of('\n');
  std::string id = nl == std::string::npos ? text : text.substr(nl + 1);
  id = id.substr(0, id.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw Failure(options.sbatch + " --parsable printed no job id: '" + text + "'");
  if (options.on_submit) options.on_submit(id);
  return id;
}

ArrayResult Wait(const ArrayJob& job, const std::string& job_id, const LaunchOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<int> run = RunIndices(job);
  const std::set<int> ours(run.begin(), run.end());
  const bool show = ProgressOnTerminal(options.progress);
  std::map<int, std::string> last_state;
  int errors = 0;
  std::string last_error;
  bool shown = false;
  const auto poll =
      std::chrono::milliseconds(static_cast<int64_t>(std::max(0.05, options.poll_seconds) * 1000));
  for (;;) {
    const CommandOutput q =
        RunCommand({options.squeue, "-h", "-r", "-j", job_id, "-t", "all", "-o", "%i|%T"});
    if (q.exit_status != 0) {
      // A job purged from the controller's memory has ended.
      if (q.output.find("Invalid job id") != std::string::npos) break;
      last_error = q.output;
      if (++errors > 30)
        throw Failure(options.squeue + " keeps failing for job " + job_id + ": " + last_error);
      std::this_thread::sleep_for(poll);
      continue;
    }
    errors = 0;
    int active = 0, running = 0, pending = 0;
    std::istringstream lines(q.output);
    std::string line;
    while (std::getline(lines, line)) {
      const size_t bar = line.find('|');
      const size_t us = line.find('_');
      if (bar == std::string::npos || us == std::string::npos || us > bar) continue;
      const std::string idx = line.substr(us + 1, bar - us - 1);
      if (idx.empty() || idx.find_first_not_of("0123456789") != std::string::npos) {
        // "ID_[1-3]": pending tasks not yet split out.
        if (IsActive(line.substr(bar + 1))) ++active, ++pending;
        continue;
      }
      const int i = std::stoi(idx);
      if (!ours.count(i)) continue;
      const std::string state = line.substr(bar + 1);
      last_state[i] = state;
      if (IsActive(state)) {
        ++active;
        if (state == "PENDING")
          ++pending;
        else
          ++running;
      }
    }
    int done = 0, failed = 0;
    for (int i : run)
      if (const auto st = ReadExitMarker(ExitMarkerPath(job, i))) (*st == 0 ? done : failed)++;
    if (show) {
      std::fprintf(stderr, "\rslurm job %s (%s): %d/%zu done, %d failed, %d running, %d pending   ",
                   job_id.c_str(), JobName(job.name).c_str(), done, run.size(), failed, running,
                   pending);
      std::fflush(stderr);
      shown = true;
    }
    const bool young = std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5);
    if (active == 0 && !(q.output.empty() && done + failed == 0 && young)) break;
    std::this_thread::sleep_for(poll);
  }
  if (shown) std::fprintf(stderr, "\n");

  ArrayResult result;
  result.job_id = job_id;
  for (int i : run) {
    TaskResult t;
    t.index = i;
    t.log = LogPath(job, i);
    t.last_state = last_state.count(i) ? last_state[i] : "";
    t.started = fs::exists(StartedMarkerPath(job, i));
    if (const auto st = ReadExitMarker(ExitMarkerPath(job, i))) {
      t.exit_status = *st;
      t.state = *st == 0 ? TaskResult::State::kDone : TaskResult::State::kFailed;
    }
    result.tasks.push_back(t);
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

bool JobActive(const std::string& job_id, const LaunchOptions& options) {
  const CommandOutput q =
      RunCommand({options.squeue, "-h", "-r", "-j", job_id, "-t", "all", "-o", "%T"});
  if (q.exit_status != 0) return false;
  std::istringstream lines(q.output);
  for (std::string state; std::getline(lines, state);)
    if (IsActive(state)) return true;
  return false;
}

void ApplySettings(const SlurmSettings& settings, ArrayJob* job) {
  job->partition = settings.partition;
  job->time_limit = settings.time_limit;
  job->cpus_per_task = settings.threads;
}

void CheckUnlaunched(const SlurmSettings& settings,
                     const std::vector<std::pair<bool, std::string>>& more) {
  std::vector<std::pair<bool, std::string>> given = {{!settings.partition.empty(), "--partition"},
                                                     {!settings.time_limit.empty(), "--time"},
                                                     {settings.dry_run, "--dry-run"}};
  given.insert(given.end(), more.begin(), more.end());
  for (const auto& [is_given, flag] : given)
    if (is_given) throw BadInput("", flag, "only with --launcher slurm");
}

ArrayResult Run(const ArrayJob& job, const LaunchOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string id = Submit(job, options);
  ArrayResult r = Wait(job, id, options);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace occ::cluster
