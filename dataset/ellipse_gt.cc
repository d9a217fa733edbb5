#include "dataset/ellipse_gt.h"

#include "dataset/atomic_io.h"
#include "dataset/layout.h"
#include "util/error.h"

namespace occ {

Json EllipsoidToJson(const Ellipsoid& e, const JsonOut& out, const std::string& field) {
  if (!IsCanonical(e, 1e-6)) {
    out.Fail(field,
             "ellipsoid is not canonical (axes descending and "
             "positive, R a rotation)");
  }
  Json j;
  j["R"] = out.Matrix(e.R, field + ".R");
  j["axes"] = out.Matrix(e.axes, field + ".axes");
  j["center"] = out.Matrix(e.center, field + ".center");
  return j;
}

Ellipsoid EllipsoidFromJson(const JsonField& f) {
  Ellipsoid e;
  e.R = f["R"].Rotation();
  const JsonField axes = f["axes"];
  e.axes = axes.Vector<3>();
  if (!(e.axes.z() > 0 && e.axes.x() >= e.axes.y() && e.axes.y() >= e.axes.z())) {
    axes.Fail("3 positive semi-axis lengths in descending order");
  }
  e.center = f["center"].Vector<3>();
  return e;
}

std::string EncodeSceneGtEllipse(const SceneGtEllipse& ellipses) {
  const JsonOut out(kSceneGtEllipseName);
  std::vector<std::pair<std::string, Json>> members;
  for (const auto& [im_id, list] : ellipses) {
    const std::string key = std::to_string(im_id);
    Json items = Json::array();
    for (size_t i = 0; i < list.size(); ++i) {
      const GtEllipse& g = list[i];
      const std::string field = key + "[" + std::to_string(i) + "]";
      Json j;
      if (g.q) {
        if (!(g.q->l > 0)) out.Fail(field + ".Q", "Ql must be positive");
        j["Q"] = Json::array({out.Number(g.q->x, field + ".Q"), out.Number(g.q->y, field + ".Q"),
                              out.Number(g.q->l, field + ".Q")});
      } else {
        j["Q"] = nullptr;
      }
      if (g.ellipse) {
        const Ellipse& e = *g.ellipse;
        if (!IsCanonical(e)) {
          out.Fail(field + ".ellipse", "ellipse is not canonical");
        }
        j["ellipse"] = Json::array({e.cx, e.cy, e.a, e.b, e.theta});
      } else {
        j["ellipse"] = nullptr;
      }
      j["inst_id"] = g.inst_id;
      j["s"] = g.s ? out.Number(*g.s, field + ".s") : Json(nullptr);
      j["visib_fract"] = out.Number(g.visib_fract, field + ".visib_fract");
      items.push_back(std::move(j));
    }
    members.emplace_back(key, std::move(items));
  }
  return DumpMemberLines(members);
}

SceneGtEllipse DecodeSceneGtEllipse(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  SceneGtEllipse out;
  for (const auto& [im_id, f] : JsonField(root, file).IdMembers()) {
    std::vector<GtEllipse>& list = out[im_id];
    for (size_t i = 0; i < f.Size(); ++i) {
      const JsonField g = f.At(i);
      GtEllipse e;
      e.inst_id = g["inst_id"].Int(0);
      const JsonField ellipse = g["ellipse"];
      if (!ellipse.IsNull()) {
        const Eigen::Matrix<double, 5, 1> v = ellipse.Vector<5>();
        const Ellipse el{v[0], v[1], v[2], v[3], v[4]};
        if (!IsCanonical(el)) {
          throw BadInput(file, ellipse.path(),
                         "expected [cx, cy, a, b, theta] with a >= b > 0 and "
                         "theta in (-pi/2, pi/2], or null");
        }
        e.ellipse = el;
      }
      const JsonField q = g["Q"];
      if (!q.IsNull()) {
        const Eigen::Vector3d v = q.Vector<3>();
        if (!(v[2] > 0)) {
          throw BadInput(file, q.path(), "expected [Qx, Qy, Ql] with Ql > 0, or null");
        }
        e.q = Square{v[0], v[1], v[2]};
      }
      const JsonField s = g["s"];
      if (!s.IsNull()) {
        e.s = s.Number();
        if (!(*e.s > 0)) s.Fail("a positive number or null");
      }
      e.visib_fract = g["visib_fract"].NumberIn(0, 1);
      list.push_back(e);
    }
  }
  return out;
}

std::string EncodeSceneGtEllipsoid(const SceneGtEllipsoid& ellipsoids) {
  const JsonOut out(kSceneGtEllipsoidName);
  std::vector<Json> items;
  for (size_t i = 0; i < ellipsoids.size(); ++i) {
    const InstanceEllipsoid& inst = ellipsoids[i];
    const std::string field = "[" + std::to_string(i) + "]";
    if (inst.inst_id != static_cast<int>(i)) {
      out.Fail(field + ".inst_id", "inst_id must equal the list index");
    }
    Json j = EllipsoidToJson(inst.ellipsoid, out, field);
    j["inst_id"] = inst.inst_id;
    j["obj_id"] = inst.obj_id;
    items.push_back(std::move(j));
  }
  return DumpElementLines(items);
}

SceneGtEllipsoid DecodeSceneGtEllipsoid(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  const JsonField list(root, file);
  SceneGtEllipsoid out;
  for (size_t i = 0; i < list.Size(); ++i) {
    const JsonField f = list.At(i);
    InstanceEllipsoid inst;
    const JsonField inst_id = f["inst_id"];
    inst.inst_id = inst_id.Int(0);
    if (inst.inst_id != static_cast<int>(i)) {
      throw BadInput(file, inst_id.path(),
                     "expected inst_id " + std::to_string(i) + " (its index in the list), found " +
                         std::to_string(inst.inst_id));
    }
    inst.obj_id = f["obj_id"].Int(1);
    inst.ellipsoid = EllipsoidFromJson(f);
    out.push_back(inst);
  }
  return out;
}

SceneGtEllipse ReadSceneGtEllipse(const std::filesystem::path& path) {
  return DecodeSceneGtEllipse(ReadFileBytes(path), path.string());
}

SceneGtEllipsoid ReadSceneGtEllipsoid(const std::filesystem::path& path) {
  return DecodeSceneGtEllipsoid(ReadFileBytes(path), path.string());
}

}  // namespace occ
