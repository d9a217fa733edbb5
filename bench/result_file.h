// Result files, "occbench-result/1" (SPEC section 5): one scoring run.
//
//   {"format": "occbench-result/1", "task": "detection2d" | "estimation3d",
//    "method": "...", "dataset": "<sha256 of MANIFEST.sha256's bytes>",
//    "params": {...},        how it was scored (thresholds, bins, inputs)
//    "metrics": {...},       ASCII keys: AP_star, AP80, MR_star, MR80,
//                            APtheta_star, O3D, angle_deg, position_mm;
//                            AP, MR and O3D in percent
//    "breakdowns": {...},    e.g. {"visibility": [{"range": [lo, hi], ...}]}
//    "extra": {...},         anything else (calibration, per instance)
//    "command": "occbench score --data ... --out ...",  reproduces the file
//    "occbench_version": "0.1.0+abc",
//    "status": "ok" | "failed", "error": "...",   a sweep cell that failed
//                            has no metrics and says why
//    "timing": {"generate_s": ..., ...}}   seconds per step; the only
//                            member that changes when a cell is rerun
//
// Written indented with sorted keys (nlohmann's map order), so equal results
// give equal bytes; non-finite numbers are refused (kFailure naming the
// field) since JSON has none: a metric without a value is null.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "dataset/json_util.h"

namespace occ {

inline constexpr char kResultFormat[] = "occbench-result/1";

struct ResultFile {
  std::string task;  // "detection2d" or "estimation3d"
  std::string method;
  std::string dataset;
  Json params = Json::object();
  Json metrics = Json::object();
  Json breakdowns = Json::object();
  Json extra = Json::object();
  std::string command;
  std::string occbench_version;
  std::string status = "ok";  // "ok" or "failed"
  std::string error;          // why, when failed
  Json timing = Json::object();
};

std::string EncodeResult(const ResultFile& r);
// BadInput naming the file and field: wrong format tag, unknown task,
// missing or mistyped member.
ResultFile DecodeResult(const std::string& text, const std::string& file);

// WriteFileAtomic of EncodeResult.
void WriteResult(const std::filesystem::path& path, const ResultFile& r);
ResultFile ReadResult(const std::filesystem::path& path);

// The command line as a shell would need it to run again: arguments joined
// by spaces, each single-quoted unless it holds only [A-Za-z0-9_./:=+,@%-].
std::string ShellCommand(const std::vector<std::string>& argv);

}  // namespace occ
