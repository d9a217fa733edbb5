// Modules loaded at run time with dlopen (the OpenImageIO reader, the
// ellipse-cnn detector with libtorch): a process that never reads a texture
// or runs ellipse-cnn never loads them (libtorch's static initialisation
// alone costs about 0.8 s per process).
//
// A module is looked for relative to the executable first, so that an
// installed or moved occbench finds its own (the install layout:
// PREFIX/bin/occbench and PREFIX/lib/occbench/<file>; also <file> beside the
// executable), and then at its build path (the build tree, and the test
// executables, which live elsewhere in it).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace occ {

// Where `file_name` is looked for, in order.
std::vector<std::filesystem::path> ModuleCandidates(const std::string& file_name,
                                                    const std::string& build_path);

// dlopen (RTLD_NOW | RTLD_LOCAL) of the first candidate that exists. On
// failure nullptr, and *error says which paths were tried and, for a file
// that exists but does not load, dlerror's reason.
void* OpenModule(const std::string& file_name, const std::string& build_path, std::string* error);

}  // namespace occ
