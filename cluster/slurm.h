// A generic Slurm array-job launcher: one task per shell command line.
//
// Given a job name, a work folder and the task commands (array index ->
// command), it writes WORK/job.sbatch:
//
//   #!/bin/bash
//   #SBATCH --job-name=NAME
//   #SBATCH --array=0-3            (only the indices to run: "1,3" on a resume)
//   #SBATCH --output=WORK/logs/task-%a.log   (stdout and stderr of a task)
//   #SBATCH --partition=P          (when given)
//   #SBATCH --time=T               (when given)
//   #SBATCH --cpus-per-task=C      (when given)
//   #SBATCH --chdir=DIR --export=ALL
//   ... case "$SLURM_ARRAY_TASK_ID" in 0) { COMMAND 0 } ;; ... esac
//
// Each task writes WORK/status/task-I.started (host, time) before its command
// and WORK/status/task-I.exit (the command's exit status) after it, renamed
// into place; a task killed or cancelled before its command ended has no exit
// marker. The script is submitted with `sbatch --parsable`, and `squeue`
// is polled until none of the job's tasks is pending or running; progress is
// shown on stderr only when it is a terminal (never in CI logs). The client
// commands run with the caller's environment, so SLURM_CONF and the like
// reach them, and the tasks get it too (--export=ALL).
//
// The work folder must be on a file system the compute nodes share with the
// submitting host (the markers and logs are read from there).
//
// Errors: BadInput (occ::Error kBadInput) for unusable arguments (an empty
// command list, a work folder whose path sbatch cannot take), Failure when
// sbatch cannot submit or squeue keeps failing. Failed tasks are results, not
// exceptions: see ArrayResult.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace occ::cluster {

struct ArrayJob {
  std::string name;                   // --job-name
  std::filesystem::path work_dir;     // job.sbatch, logs/, status/ (absolute is best)
  std::vector<std::string> commands;  // array index -> shell command line (bash)
  std::vector<int> run;               // indices to submit; empty: all
  std::string partition;              // empty: the cluster's default
  std::string time_limit;             // sbatch --time (e.g. "30", "1:00:00", "1-0"); empty: default
  int cpus_per_task = 0;              // 0: not given
  std::filesystem::path chdir;        // the tasks' working folder; empty: the current one
  std::vector<std::string> sbatch_options;  // more "#SBATCH" lines, e.g. "--mem=8G"
};

// Where a task's files are.
std::filesystem::path ScriptPath(const ArrayJob& job);
std::filesystem::path LogPath(const ArrayJob& job, int index);
std::filesystem::path StartedMarkerPath(const ArrayJob& job, int index);
std::filesystem::path ExitMarkerPath(const ArrayJob& job, int index);

// The sbatch script's text (nothing written). BadInput for unusable jobs.
std::string SbatchScript(const ArrayJob& job);

// "0-3", "1,3,5-7": Slurm's --array syntax for sorted unique indices.
std::string ArrayRange(std::vector<int> indices);

// Single-quoted for bash: 'it'\''s'.
std::string ShellQuote(const std::string& word);

struct TaskResult {
  enum class State { kDone, kFailed, kUnfinished };
  int index = 0;
  State state = State::kUnfinished;
  int exit_status = -1;    // kDone: 0, kFailed: the status; kUnfinished: -1
  std::string last_state;  // last state squeue showed (CANCELLED, TIMEOUT, ...), or ""
  bool started = false;    // its start marker exists
  std::filesystem::path log;
  // One line: "task 1: exit status 3 (log: WORK/logs/task-1.log)".
  std::string Describe() const;
};

struct ArrayResult {
  std::string job_id;
  std::vector<TaskResult> tasks;  // the indices run, ascending
  double seconds = 0;             // submission to the end of the last task
  bool ok() const;
  std::vector<const TaskResult*> failed() const;
};

struct LaunchOptions {
  bool progress = false;      // a progress line on stderr, if it is a terminal
  double poll_seconds = 2.0;  // squeue interval
  std::string sbatch = "sbatch", squeue = "squeue";
  // Called once the job is submitted (job id), e.g. to print it.
  std::function<void(const std::string&)> on_submit;
};

// What a verb's `--launcher slurm` options say, the same for every verb
// that launches (generate, sweep): where and how long its tasks run, and how
// the launcher submits and waits. The verb adds its own job (name, work
// folder, commands).
struct SlurmSettings {
  std::string partition;   // --partition; empty: the cluster's default
  std::string time_limit;  // --time; empty: the cluster's default
  int threads = 0;         // per task: its --threads and --cpus-per-task; 0: all cores
  bool dry_run = false;    // --dry-run: print the sbatch script, submit nothing
  std::string executable;  // the occbench binary the tasks run
  LaunchOptions launch;    // --poll, progress (on a terminal), sbatch and squeue
};

// The job's partition, time limit and cpus_per_task from the settings.
void ApplySettings(const SlurmSettings& settings, ArrayJob* job);

// Without a launcher the settings' options mean nothing: BadInput naming
// the first given of --partition, --time and --dry-run, then of `more`
// (a verb's own, e.g. {shards given, "--shards"}), "only with --launcher
// slurm".
void CheckUnlaunched(const SlurmSettings& settings,
                     const std::vector<std::pair<bool, std::string>>& more = {});

// Writes the script (atomically), removes the run indices' old markers and
// logs, submits it and returns the job id.
std::string Submit(const ArrayJob& job, const LaunchOptions& options = {});

// Polls squeue until none of the job's tasks is pending or running, then
// reads the markers.
ArrayResult Wait(const ArrayJob& job, const std::string& job_id, const LaunchOptions& options = {});

// True while squeue shows a task of the job pending or running (false once
// it has ended or is unknown to the controller).
bool JobActive(const std::string& job_id, const LaunchOptions& options = {});

// Submit, then Wait.
ArrayResult Run(const ArrayJob& job, const LaunchOptions& options = {});

// Runs argv (argv[0] looked up in PATH) with the caller's environment; stdout
// and stderr are captured together. exit_status 127 when it cannot start.
struct CommandOutput {
  int exit_status = 0;
  std::string output;
};
CommandOutput RunCommand(const std::vector<std::string>& argv);

}  // namespace occ::cluster
