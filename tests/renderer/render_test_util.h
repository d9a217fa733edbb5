// Meshes, cameras and reference formulas for the renderer tests, written
// independently of the renderer's code.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "geometry/ellipsoid.h"
#include "geometry/projection.h"
#include "scenes/mesh.h"

namespace occ::test {

// A UV sphere: every vertex on the sphere of radius r about the origin
// (so the mesh lies inside the sphere), outward normals.
TriangleMesh MakeSphere(double radius, int rings, int segments);

// An axis-aligned box with half extents h about the origin.
TriangleMesh MakeBox(const Eigen::Vector3d& h);

// The square [-s, s]^2 in the plane z = 0, normal +z, UVs (0, 0) at (-s, -s)
// to (1, 1) at (s, s).
TriangleMesh MakePlane(double s);

Ellipsoid Sphere(const Eigen::Vector3d& center, double radius);

// Nearest z_c of the ray through pixel (u, v) with the sphere, or -1.
double RaySphereDepth(const Camera& camera, double u, double v, const Eigen::Vector3d& center,
                      double radius);

// sRGB encoding of a linear value in [0, 1] to 8 bits (IEC 61966-2-1).
int SrgbByte(double linear);

// Writes an 8-bit RGB image (row 0 on top) for texture and background tests.
void WriteRgbImage(const std::string& path, int width, int height, const uint8_t* rgb);

}  // namespace occ::test
