#include "tests/renderer/render_test_util.h"

#include <OpenImageIO/imageio.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace occ::test {

TriangleMesh MakeSphere(double radius, int rings, int segments) {
  TriangleMesh m;
  const double pi = 3.14159265358979323846;
  // Poles plus (rings - 1) latitude circles.
  m.positions.push_back({0, 0, radius});
  for (int i = 1; i < rings; ++i) {
    const double th = pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * pi * j / segments;
      m.positions.push_back(radius * Eigen::Vector3d(std::sin(th) * std::cos(ph),
                                                     std::sin(th) * std::sin(ph), std::cos(th)));
    }
  }
  m.positions.push_back({0, 0, -radius});
  const int south = static_cast<int>(m.positions.size()) - 1;
  auto ring = [segments](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) {
    m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
    m.triangles.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
  }
  for (int i = 1; i + 1 < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  for (const Eigen::Vector3d& p : m.positions) m.normals.push_back((p / radius).cast<float>());
  return m;
}

TriangleMesh MakeBox(const Eigen::Vector3d& h) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back(
        {(i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()});
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

TriangleMesh MakePlane(double s) {
  TriangleMesh m;
  m.positions = {{-s, -s, 0}, {s, -s, 0}, {s, s, 0}, {-s, s, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  return m;
}

Ellipsoid Sphere(const Eigen::Vector3d& center, double radius) {
  Ellipsoid e;
  e.center = center;
  e.axes = Eigen::Vector3d::Constant(radius);
  return e;
}

double RaySphereDepth(const Camera& camera, double u, double v, const Eigen::Vector3d& center,
                      double radius) {
  // Direction with z_c = 1, so the ray parameter is the depth.
  const Eigen::Vector3d d_c = camera.K.inverse() * Eigen::Vector3d(u, v, 1);
  const Eigen::Vector3d d = camera.R_w2c.transpose() * (d_c / d_c.z());
  const Eigen::Vector3d o = camera.Centre() - center;
  const double a = d.dot(d), b = 2 * o.dot(d), c = o.dot(o) - radius * radius;
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return -1;
  return (-b - std::sqrt(disc)) / (2 * a);
}

int SrgbByte(double linear) {
  const double c = std::min(1.0, std::max(0.0, linear));
  const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
  return static_cast<int>(std::lround(255 * s));
}

void WriteRgbImage(const std::string& path, int width, int height, const uint8_t* rgb) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw std::runtime_error("cannot create " + path);
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb) || !out->close())
    throw std::runtime_error("cannot write " + path);
}

}  // namespace occ::test
