// MANIFEST.sha256: "<sha256>  <relative path>\n" per file, as sha256sum
// writes it, sorted by path bytewise, listing every file under the dataset
// folder except MANIFEST.sha256 itself; `sha256sum -c MANIFEST.sha256` run
// inside the dataset verifies it. The dataset's identity (SPEC section 5,
// the "dataset" field of method files) is the sha256 of the manifest's bytes.
//
// Files are hashed in parallel (TBB); the output never depends on the order
// in which they were hashed. Paths are '/'-separated; a name holding a
// newline or a backslash (which sha256sum would escape) is refused.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace occ {

struct ManifestEntry {
  std::string sha256;  // lowercase hex
  std::string path;    // relative to the dataset folder, '/'-separated
};

// Every non-folder entry under dir (relative paths, sorted bytewise), except
// the top-level MANIFEST.sha256.
std::vector<std::string> ListDatasetFiles(const std::filesystem::path& dir);

std::vector<ManifestEntry> ComputeManifest(const std::filesystem::path& dir);

std::string FormatManifest(const std::vector<ManifestEntry>& entries);

// BadInput naming `file` and the line for a malformed manifest. Accepts the
// binary-mode marker "<hash> *<path>" too.
std::vector<ManifestEntry> ParseManifest(const std::string& text, const std::string& file);

// Computes and writes dir/MANIFEST.sha256; returns the dataset hash.
std::string WriteManifest(const std::filesystem::path& dir);

// sha256 of the bytes of dir/MANIFEST.sha256 (BadInput if it is missing).
std::string DatasetHash(const std::filesystem::path& dir);

struct ManifestCheck {
  std::vector<std::string> missing;     // listed, not on disk
  std::vector<std::string> mismatched;  // on disk, different bytes
  std::vector<std::string> extra;       // on disk, not listed
  bool ok() const { return missing.empty() && mismatched.empty() && extra.empty(); }
  // One line per problem, e.g. "mismatched: train/000000/rgb/000000.png".
  std::string Summary() const;
};

// Recomputes every file's hash against dir/MANIFEST.sha256 (BadInput when
// the manifest is missing or malformed).
ManifestCheck VerifyManifest(const std::filesystem::path& dir);

// VerifyManifest, throwing BadInput naming the manifest, the first bad path
// (as the field) and the summary when the check fails.
void CheckManifest(const std::filesystem::path& dir);

}  // namespace occ
