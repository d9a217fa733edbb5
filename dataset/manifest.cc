#include "dataset/manifest.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>

#include "dataset/atomic_io.h"
#include "dataset/layout.h"
#include "dataset/sha256.h"
#include "util/error.h"

namespace occ {

namespace fs = std::filesystem;

namespace {

bool IsHex64(const std::string& s) {
  if (s.size() != 64) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F'))) {
      return false;
    }
  }
  return true;
}

std::vector<std::string> HashAll(const fs::path& dir, const std::vector<std::string>& paths) {
  std::vector<std::string> hashes(paths.size());
  tbb::parallel_for(size_t{0}, paths.size(),
                    [&](size_t i) { hashes[i] = Sha256FileHex(dir / paths[i]); });
  return hashes;
}

}  // namespace

std::vector<std::string> ListDatasetFiles(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw BadInput(dir.string(), "", "expected a dataset folder");
  }
  std::vector<std::string> out;
  fs::recursive_directory_iterator it(dir, ec), end;
  if (ec) throw BadInput(dir.string(), "", "cannot list: " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) throw BadInput(dir.string(), "", "cannot list: " + ec.message());
    if (it->is_directory(ec)) continue;
    std::string rel = it->path().lexically_relative(dir).generic_string();
    if (rel == kManifestName) continue;
    out.push_back(std::move(rel));
  }
  if (ec) throw BadInput(dir.string(), "", "cannot list: " + ec.message());
  std::sort(out.begin(), out.end());  // char_traits<char>: bytewise
  return out;
}

std::vector<ManifestEntry> ComputeManifest(const fs::path& dir) {
  const std::vector<std::string> paths = ListDatasetFiles(dir);
  for (const std::string& p : paths) {
    if (p.find_first_of("\n\r\\") != std::string::npos) {
      throw Error(Error::Kind::kFailure, (dir / p).string(), "",
                  "file names with newlines or backslashes are not allowed "
                  "in a dataset");
    }
  }
  const std::vector<std::string> hashes = HashAll(dir, paths);
  std::vector<ManifestEntry> out(paths.size());
  for (size_t i = 0; i < paths.size(); ++i) out[i] = {hashes[i], paths[i]};
  return out;
}

std::string FormatManifest(const std::vector<ManifestEntry>& entries) {
  std::string out;
  out.reserve(entries.size() * 100);
  for (const ManifestEntry& e : entries) {
    out += e.sha256;
    out += "  ";
    out += e.path;
    out += '\n';
  }
  return out;
}

std::vector<ManifestEntry> ParseManifest(const std::string& text, const std::string& file) {
  std::vector<ManifestEntry> out;
  size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    ++line_no;
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    const std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    const std::string field = "line " + std::to_string(line_no);
    if (line.size() < 67 || !IsHex64(line.substr(0, 64)) || line[64] != ' ' ||
        (line[65] != ' ' && line[65] != '*')) {
      throw BadInput(file, field, "expected \"<64 hex digits>  <relative path>\"");
    }
    ManifestEntry e{line.substr(0, 64), line.substr(66)};
    std::transform(e.sha256.begin(), e.sha256.end(), e.sha256.begin(),
                   [](char c) { return c >= 'A' && c <= 'F' ? c + 32 : c; });
    const fs::path p(e.path);
    const bool escapes =
        std::any_of(p.begin(), p.end(), [](const fs::path& part) { return part == ".."; });
    if (p.is_absolute() || escapes || e.path.back() == '\r') {
      throw BadInput(file, field,
                     "expected a relative path inside the dataset, got \"" + e.path + "\"");
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::string WriteManifest(const fs::path& dir) {
  const std::string text = FormatManifest(ComputeManifest(dir));
  WriteFileAtomic(dir / kManifestName, text);
  return Sha256Hex(text);
}

std::string DatasetHash(const fs::path& dir) {
  return Sha256Hex(ReadFileBytes(dir / kManifestName));
}

std::string ManifestCheck::Summary() const {
  std::string out;
  for (const auto& p : missing) out += "missing: " + p + "\n";
  for (const auto& p : mismatched) out += "mismatched: " + p + "\n";
  for (const auto& p : extra) out += "extra: " + p + "\n";
  return out;
}

ManifestCheck VerifyManifest(const fs::path& dir) {
  const fs::path manifest_path = dir / kManifestName;
  const std::vector<ManifestEntry> listed =
      ParseManifest(ReadFileBytes(manifest_path), manifest_path.string());
  std::map<std::string, std::string> expected;
  for (const ManifestEntry& e : listed) {
    if (!expected.emplace(e.path, e.sha256).second) {
      throw BadInput(manifest_path.string(), e.path, "listed twice");
    }
  }
  const std::vector<std::string> on_disk = ListDatasetFiles(dir);
  ManifestCheck check;
  std::vector<std::string> to_hash;
  for (const std::string& p : on_disk) {
    if (expected.count(p)) {
      to_hash.push_back(p);
    } else {
      check.extra.push_back(p);
    }
  }
  const std::vector<std::string> hashes = HashAll(dir, to_hash);
  for (size_t i = 0; i < to_hash.size(); ++i) {
    if (hashes[i] != expected[to_hash[i]]) check.mismatched.push_back(to_hash[i]);
  }
  for (const auto& [p, h] : expected) {
    if (!std::binary_search(on_disk.begin(), on_disk.end(), p)) {
      check.missing.push_back(p);
    }
  }
  return check;
}

void CheckManifest(const fs::path& dir) {
  const ManifestCheck check = VerifyManifest(dir);
  if (check.ok()) return;
  const std::string first = !check.missing.empty()      ? check.missing[0]
                            : !check.mismatched.empty() ? check.mismatched[0]
                                                        : check.extra[0];
  throw BadInput((dir / kManifestName).string(), first,
                 "dataset does not match its manifest:\n" + check.Summary());
}

}  // namespace occ
