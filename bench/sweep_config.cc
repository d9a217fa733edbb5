// Sweep configs: parsing, validation and the bundled ones.
#include <cmath>
#include <cstdio>
#include <set>

#include "bench/score2d.h"
#include "bench/sweep.h"
#include "dataset/strict_json.h"
#include "util/error.h"

namespace occ {
namespace {

const std::set<std::string> kDetectors = {"bbox", "maskfit", "ellipse-unc", "oracle-noise",
                                          "ellipse-cnn"};
const std::set<std::string> kEstimators = {"bbox-plus", "ellipse-plus", "e-var", "evar-kl"};

std::string Join(const std::set<std::string>& s) {
  std::string out;
  for (const std::string& x : s) out += (out.empty() ? "" : ", ") + x;
  return out;
}

bool FileSafe(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) {
      return false;
    }
  }
  return s != "." && s != "..";
}

std::vector<std::string> Names(JsonReader& r, const std::string& key,
                               const std::set<std::string>& allowed) {
  std::vector<std::string> out;
  if (!r.Has(key)) return out;
  const Json& a = r.json().at(key);
  if (!a.is_array()) throw r.Bad(key, "expected a list of names");
  std::set<std::string> seen;
  for (size_t i = 0; i < a.size(); ++i) {
    const std::string field = key + "[" + std::to_string(i) + "]";
    if (!a[i].is_string() || !allowed.count(a[i].get<std::string>())) {
      throw r.Bad(field, "expected one of: " + Join(allowed));
    }
    if (!seen.insert(a[i].get<std::string>()).second) {
      throw r.Bad(field, "expected each name once");
    }
    out.push_back(a[i].get<std::string>());
  }
  return out;
}

std::pair<double, double> Bin(const Json& v, JsonReader& r, const std::string& field) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    throw r.Bad(field, "expected [lo, hi]");
  }
  const double lo = v[0].get<double>(), hi = v[1].get<double>();
  if (!(lo >= 0 && lo < hi && hi <= 1)) {
    throw r.Bad(field, "expected 0 <= lo < hi <= 1");
  }
  return {lo, hi};
}

void ParseDatasets(JsonReader& r, const std::filesystem::path& base, SweepConfig& c) {
  std::set<std::string> names;
  for (JsonReader& d : r.Array("datasets")) {
    SweepDataset proto;
    proto.group = d.String("name");
    if (!FileSafe(proto.group)) {
      throw d.Bad("name", "expected letters, digits, '-', '_' or '.'");
    }
    const bool has_preset = d.Has("preset"), has_config = d.Has("config"), has_bop = d.Has("bop");
    if (int(has_preset) + int(has_config) + int(has_bop) != 1) {
      throw d.Bad("preset", "expected exactly one of \"preset\", \"config\" and \"bop\"");
    }
    if (has_bop) {
      // A BOP dataset on disk, annotated once (`occbench annotate`).
      const std::filesystem::path p = d.String("bop");
      proto.bop = (p.is_absolute() ? p : base / p).lexically_normal().string();
      std::error_code ec;
      if (!std::filesystem::is_directory(proto.bop, ec))
        throw d.Bad("bop",
                    "expected a BOP dataset folder, found none at '" + ShortValue(proto.bop) + "'");
      if (d.Has("split")) proto.bop_split = d.String("split");
      for (const char* key : {"override", "seed", "seeds", "visibility", "visibility_bins"})
        if (d.Has(key))
          throw d.Bad(key, "expected no \"" + std::string(key) +
                               "\" with \"bop\" (a BOP dataset is annotated as it is)");
    } else if (d.Has("split")) {
      throw d.Bad("split", "expected \"split\" only with \"bop\"");
    }
    if (has_preset) proto.preset = d.String("preset");
    if (has_config) {
      const std::filesystem::path p = d.String("config");
      proto.config = (p.is_absolute() ? p : base / p).lexically_normal().string();
      // Checked here, before the sweep makes its folder: a config missing
      // or not a file is the sweep config's bad field.
      std::error_code ec;
      if (!std::filesystem::is_regular_file(proto.config, ec)) {
        throw d.Bad("config",
                    "expected a generator config file, found " +
                        std::string(std::filesystem::exists(proto.config, ec) ? "no regular file"
                                                                              : "nothing") +
                        " at '" + ShortValue(proto.config) + "'");
      }
    }
    if (d.Has("override")) {
      proto.override = d.json().at("override");
      if (!proto.override.is_object()) {
        throw d.Bad("override", "expected a JSON object (a merge patch)");
      }
      if (proto.override.contains("preset")) {
        throw d.Bad("override.preset", "expected no preset inside an override");
      }
    }
    std::vector<std::optional<uint64_t>> seeds;
    if (d.Has("seed") && d.Has("seeds")) {
      throw d.Bad("seeds", "expected one of \"seed\" and \"seeds\"");
    }
    auto seed_of = [&](const Json& v, const std::string& field) {
      if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<int64_t>() >= 0)) {
        throw d.Bad(field, "expected an integer >= 0");
      }
      return v.get<uint64_t>();
    };
    if (d.Has("seed")) seeds.push_back(seed_of(d.json().at("seed"), "seed"));
    if (d.Has("seeds")) {
      const Json& a = d.json().at("seeds");
      if (!a.is_array() || a.empty()) throw d.Bad("seeds", "expected a non-empty list");
      for (size_t i = 0; i < a.size(); ++i) {
        seeds.push_back(seed_of(a[i], "seeds[" + std::to_string(i) + "]"));
      }
    }
    if (seeds.empty()) seeds.push_back(std::nullopt);
    std::vector<std::optional<std::pair<double, double>>> bins;
    if (d.Has("visibility") && d.Has("visibility_bins")) {
      throw d.Bad("visibility_bins", "expected one of \"visibility\" and \"visibility_bins\"");
    }
    if (d.Has("visibility")) {
      bins.push_back(Bin(d.json().at("visibility"), d, "visibility"));
    }
    if (d.Has("visibility_bins")) {
      const Json& a = d.json().at("visibility_bins");
      if (!a.is_array() || a.empty()) {
        throw d.Bad("visibility_bins", "expected a non-empty list of [lo, hi]");
      }
      for (size_t i = 0; i < a.size(); ++i) {
        bins.push_back(Bin(a[i], d, "visibility_bins[" + std::to_string(i) + "]"));
      }
    }
    if (bins.empty()) bins.push_back(std::nullopt);
    d.CheckNoUnknownKeys();
    for (const auto& s : seeds) {
      for (const auto& b : bins) {
        SweepDataset e = proto;
        e.seed = s;
        e.visibility = b;
        e.name = e.group;
        if (s && seeds.size() > 1) e.name += "-s" + std::to_string(*s);
        if (b && bins.size() > 1) {
          e.name += "-v" + ShortDecimal(b->first) + "-" + ShortDecimal(b->second);
        }
        if (!names.insert(e.name).second) {
          throw d.Bad("name",
                      "expected a name no other dataset of the sweep has ('" + e.name + "')");
        }
        c.datasets.push_back(e);
      }
    }
  }
  if (c.datasets.empty()) throw r.Bad("datasets", "expected at least one dataset");
}

void ParseViews(JsonReader& r, SweepConfig& c) {
  std::set<std::string> ids;
  auto add = [&](ViewSetting v, const std::string& field) {
    if (!ids.insert(v.id).second) throw r.Bad(field, "expected each setting once");
    c.views.push_back(v);
  };
  if (r.Has("view_ratios")) {
    const Json& a = r.json().at("view_ratios");
    if (!a.is_array()) throw r.Bad("view_ratios", "expected a list of ratios in (0, 1]");
    for (size_t i = 0; i < a.size(); ++i) {
      const std::string field = "view_ratios[" + std::to_string(i) + "]";
      if (!a[i].is_number() || !(a[i].get<double>() > 0 && a[i].get<double>() <= 1)) {
        throw r.Bad(field, "expected a ratio in (0, 1]");
      }
      const double q = a[i].get<double>();
      ViewSetting v;
      if (q == 1) {
        v.id = "all";
      } else {
        v.id = "ratio-" + ShortDecimal(q);
        v.ratio = q;
      }
      v.label = RatioLabel(q);
      add(v, field);
    }
  }
  if (r.Has("views")) {
    const Json& a = r.json().at("views");
    if (!a.is_array()) throw r.Bad("views", "expected a list of view counts or \"all\"");
    for (size_t i = 0; i < a.size(); ++i) {
      const std::string field = "views[" + std::to_string(i) + "]";
      ViewSetting v;
      if (a[i].is_string() && a[i].get<std::string>() == "all") {
        v.id = "all";
        v.label = "all";
      } else if (a[i].is_number_integer() && a[i].get<int64_t>() >= 1 &&
                 a[i].get<int64_t>() <= 100000) {
        v.views = static_cast<int>(a[i].get<int64_t>());
        v.id = "views-" + std::to_string(v.views);
        v.label = "K=" + std::to_string(v.views);
      } else {
        throw r.Bad(field, "expected a view count >= 1 or \"all\"");
      }
      add(v, field);
    }
  }
}

}  // namespace

std::string ShortDecimal(double v) {
  char buf[32];
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string RatioLabel(double r) {
  if (r == 1) return "1";
  const double inv = 1 / r;
  if (std::abs(inv - std::round(inv)) < 1e-9) {
    return "1/" + std::to_string(static_cast<int>(std::round(inv)));
  }
  return ShortDecimal(r);
}

SweepConfig ParseSweepConfig(const Json& j, const std::string& file,
                             const std::filesystem::path& base_dir) {
  JsonReader r(j, file);
  if (r.String("format") != kSweepFormat) {
    throw r.Bad("format", std::string("expected \"") + kSweepFormat + "\"");
  }
  SweepConfig c;
  c.file = file;
  c.name = r.String("name", std::filesystem::path(file).stem().string());
  if (!FileSafe(c.name)) throw r.Bad("name", "expected letters, digits, '-', '_' or '.'");
  r.String("description", "");
  ParseDatasets(r, base_dir, c);
  c.detectors = Names(r, "detectors", kDetectors);
  c.estimators = Names(r, "estimators", kEstimators);
  if (r.Has("estimate_from") && r.json().at("estimate_from").is_array()) {
    c.estimate_from = Names(r, "estimate_from", kDetectors);
    if (c.estimate_from.empty()) {
      throw r.Bad("estimate_from", "expected at least one detector");
    }
  } else {
    c.estimate_from = {
        r.Choice("estimate_from", c.estimate_from.front(), {kDetectors.begin(), kDetectors.end()})};
  }
  if (r.Has("associate")) c.associate = r.Choice("associate", "", {"gt"});
  ParseViews(r, c);
  c.visibility_bin_width = r.Number("visibility_bin_width", 0.1);
  if (!(c.visibility_bin_width >= 0 && c.visibility_bin_width <= 1)) {
    throw r.Bad("visibility_bin_width", "expected a width in [0, 1] (0: no breakdown)");
  }
  // The width that each score step gets as --bin-width, checked as score
  // checks it, before any step runs.
  if (c.visibility_bin_width > 0) {
    const std::string problem = VisibilityBinWidthProblem(c.visibility_bin_width);
    if (!problem.empty()) throw r.Bad("visibility_bin_width", problem + " (0: no breakdown)");
  }
  if (c.detectors.empty() && c.estimators.empty()) {
    throw r.Bad("detectors", "expected at least one detector or estimator");
  }
  if (!c.estimators.empty() && c.views.empty()) {
    throw r.Bad("view_ratios", "expected view_ratios or views for the estimators");
  }
  r.CheckNoUnknownKeys();
  return c;
}

SweepConfig LoadSweepConfig(const std::string& name_or_path) {
  const std::filesystem::path p = name_or_path;
  if (!std::filesystem::is_regular_file(p)) {
    for (const BundledSweep& b : BundledSweeps()) {
      if (b.name == name_or_path) {
        SweepConfig c = ParseSweepConfig(Json::parse(b.json), "sweep:" + b.name,
                                         std::filesystem::current_path());
        c.source = b.name;
        return c;
      }
    }
    std::string names;
    for (const BundledSweep& b : BundledSweeps()) names += (names.empty() ? "" : ", ") + b.name;
    throw BadInput(name_or_path, "--config",
                   "expected a sweep config file or a bundled sweep (" + names + ")");
  }
  SweepConfig c =
      ParseSweepConfig(LoadJsonFile(p), p.string(), std::filesystem::absolute(p).parent_path());
  c.source = p.string();
  return c;
}

}  // namespace occ
