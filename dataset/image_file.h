// The image files of a BOP image as datasets store them (BOP's layout: rgb/
// or gray/, depth/), found by extension, and an image's size read from its
// header alone. occbench writes rgb/IIIIII.png and depth/IIIIII.png; a
// dataset annotated from a BOP one (annotate --bop) keeps the source's: JPEG
// photographs (YCB-V's, HOPE's), gray/ instead of rgb/ (ITODD), no depth.
#pragma once

#include <filesystem>
#include <initializer_list>
#include <string>
#include <utility>

namespace occ {

// The first of sub/stem + each extension that is a file under scene_dir,
// relative to it (generic separators); empty when there is none.
std::string FindFileIn(const std::filesystem::path& scene_dir, const std::string& sub,
                       const std::string& stem, std::initializer_list<const char*> extensions);

// rgb/IIIIII with .png, .jpg, .jpeg, .PNG or .JPG, else gray/IIIIII with
// .png, .jpg or .tif, relative to scene_dir (generic separators); empty when
// there is none.
std::string FindImageFile(const std::filesystem::path& scene_dir, int im_id);

// depth/IIIIII.png or .tif relative to scene_dir; empty when there is none.
std::string FindDepthFile(const std::filesystem::path& scene_dir, int im_id);

// Width and height from a PNG's IHDR or a JPEG's frame header (SOF), the
// file read no further. BadInput naming the file (field IHDR or SOF) for an
// implausible or missing size, or a file that is neither.
std::pair<int, int> ImageFileSize(const std::filesystem::path& path);

}  // namespace occ
