// Bounds on what a mesh file may make the loader allocate, checked on the
// file's header before assimp reads it (issue 14: a 309-byte OFF file that
// declares 3.5e11 vertices made assimp allocate 16 GB).
//
// Formats whose header declares element counts are checked against the
// file's size: OFF (vertex and face counts: a vertex takes at least 6 bytes
// of text, a face at least 2) and PLY (every `element` line: at least the
// bytes of its properties in binary files, 2 bytes a property in ASCII
// ones). A file whose counts need more than twice its size (plus 64 KiB;
// slightly truncated files that assimp reads pass) is refused as bad input
// naming the file and the counts. Formats without such counts (OBJ, ASCII STL) grow
// with the file; binary STL's facet count is checked by assimp itself.
// A PLY header with no end_header line in its first 64 KiB is refused too
// (assimp's reader never returns on one).
#pragma once

#include <string>

namespace occ {

// Throws occ::Error kBadInput (the file named, field "header") when the
// header of `path` declares more elements than its size can hold. Files of
// other formats, and headers it cannot parse (assimp then refuses them), pass.
void CheckMeshHeader(const std::string& path);

}  // namespace occ
