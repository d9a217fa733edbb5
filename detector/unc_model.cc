#include "detector/unc_model.h"

#include <Eigen/Dense>
#include <cmath>

#include "dataset/atomic_io.h"
#include "dataset/strict_json.h"
#include "detector/lbfgs.h"
#include "util/error.h"

namespace occ {

const char* const kFeatureNames[kNumFeatures] = {
    "bias",       "free_share",   "occluded_share", "border_share", "rms_over_Ql",
    "coverage",   "log_area_fit", "log_area_mvee",  "log_fit_mvee", "fit_s",
    "log_aspect", "log_size_mm",  "log_Ql",         "fitted"};

namespace {

constexpr char kModelFormat[] = "occbench-detector-model/1";

double Dot(const Features& a, const Features& b) {
  double s = 0;
  for (int k = 0; k < kNumFeatures; ++k) s += a[k] * b[k];
  return s;
}

Features Standardise(const UncModel& m, const Features& f) {
  Features z;
  for (int k = 0; k < kNumFeatures; ++k) z[k] = (f[k] - m.mean[k]) / m.scale[k];
  return z;
}

double WrapHalf(double t) {  // into (-1/2, 1/2]
  t -= std::floor(t + 0.5);
  return t <= -0.5 ? t + 1 : t;
}

double ClampAlpha(double a) { return std::clamp(a, -40.0, 20.0); }

}  // namespace

Features ComputeFeatures(const Silhouette& s, const EllipseFit& fit, const Square& q, double fx) {
  Features f{};
  const double edges = std::max(1, s.edges());
  const double el = 2 * std::hypot(fit.ellipse.a, fit.ellipse.b);
  f[0] = 1;
  f[1] = s.free.size() / edges;
  f[2] = s.occluded.size() / edges;
  f[3] = s.border.size() / edges;
  f[4] = fit.rms_px / q.l;
  f[5] = fit.coverage;
  f[6] = std::log(s.area / fit.ellipse.area());
  f[7] = std::log(s.area / fit.mvee.area());
  f[8] = std::log(fit.ellipse.area() / fit.mvee.area());
  f[9] = q.l / el;
  f[10] = std::log(fit.ellipse.b / fit.ellipse.a);
  f[11] = s.median_depth_mm > 0 ? std::log(el * s.median_depth_mm / fx / 100) : 0;
  f[12] = std::log(q.l / 100);
  f[13] = fit.fitted ? 1 : 0;
  return f;
}

KlTerm OffsetKlLoss(double e, double alpha) {
  const double w = std::exp(-alpha);
  if (std::abs(e) <= 1) {
    return {0.5 * w * e * e + 0.5 * alpha, w * e, -0.5 * w * e * e + 0.5};
  }
  const double l1 = std::abs(e) - 0.5;
  return {w * l1 + 0.5 * alpha, w * (e > 0 ? 1 : -1), -w * l1 + 0.5};
}

KlTerm ObservationKlLoss(double d, double alpha_d) {
  const double w = std::exp(-alpha_d);
  const double sl1 = d <= 1 ? 0.5 * d * d : d - 0.5;
  return {w * sl1 + 0.5 * alpha_d, 0, -w * sl1 + 0.5};
}

std::array<double, 6> OffsetErrors(const Offsets& gt, const Offsets& pred) {
  std::array<double, 6> e;
  for (int j = 0; j < 6; ++j) e[j] = gt[j] - pred[j];
  e[kDtheta] = RectifiedThetaOffsetDifference(gt[kDtheta], pred[kDtheta]);
  return e;
}

UncPrediction PredictUnc(const UncModel& m, const Features& f, const Offsets& fit) {
  const Features z = Standardise(m, f);
  UncPrediction p;
  for (int j = 0; j < 6; ++j) {
    p.offsets[j] = fit[j] + Dot(m.correction[j], z);
    p.sigma[j] = std::exp(0.5 * ClampAlpha(Dot(m.log_var[j], z)));
  }
  p.offsets[kDtheta] = WrapHalf(p.offsets[kDtheta]);
  // Keep s' = 2 exp(ds) - 1 in [0.02, 1.5].
  p.offsets[kDs] = std::clamp(p.offsets[kDs], std::log(0.51), std::log(1.25));
  p.sigma_obs = std::exp(0.5 * ClampAlpha(Dot(m.log_var_obs, z)));
  return p;
}

UncModel TrainUncModel(const std::vector<TrainingSample>& samples, const TrainOptions& o) {
  const int n = static_cast<int>(samples.size());
  if (n < 2 * kNumFeatures) {
    throw BadInput("", "samples",
                   "need at least " + std::to_string(2 * kNumFeatures) +
                       " training instances, got " + std::to_string(n));
  }
  constexpr int F = kNumFeatures;
  UncModel m;
  m.mean[0] = 0;
  m.scale[0] = 1;
  double wsum = 0;
  for (const auto& t : samples) wsum += t.weight;
  if (!(wsum > 0)) throw BadInput("", "samples", "weights sum to zero");
  for (int k = 1; k < F; ++k) {
    double s = 0, s2 = 0;
    for (const auto& t : samples) s += t.weight * t.features[k];
    const double mu = s / wsum;
    for (const auto& t : samples) s2 += t.weight * (t.features[k] - mu) * (t.features[k] - mu);
    const double sd = std::sqrt(s2 / wsum);
    m.mean[k] = mu;
    m.scale[k] = sd > 1e-9 ? sd : 1;
  }
  std::vector<Features> z(n);
  for (int i = 0; i < n; ++i) z[i] = Standardise(m, samples[i].features);
  LbfgsOptions lo;
  lo.max_iterations = o.max_iterations;
  // Offsets: x = [w (F), v (F)] per offset j, eq. 6 + ridge.
  for (int j = 0; j < 6; ++j) {
    std::vector<double> r(n);
    double r2 = 0;
    for (int i = 0; i < n; ++i) {
      r[i] = OffsetErrors(samples[i].gt, samples[i].fit)[j];
      r2 += samples[i].weight * r[i] * r[i];
    }
    Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * F);
    x[F] = std::log(r2 / wsum + 1e-12);
    auto objective = [&](const Eigen::VectorXd& x, Eigen::VectorXd* g) {
      g->setZero(2 * F);
      double total = 0;
      for (int i = 0; i < n; ++i) {
        double corr = 0, alpha = 0;
        for (int k = 0; k < F; ++k) {
          corr += x[k] * z[i][k];
          alpha += x[F + k] * z[i][k];
        }
        const KlTerm t = OffsetKlLoss(r[i] - corr, ClampAlpha(alpha));
        const double w = samples[i].weight;
        total += w * t.value;
        for (int k = 0; k < F; ++k) {
          (*g)[k] -= w * t.d_e * z[i][k];
          (*g)[F + k] += w * t.d_alpha * z[i][k];
        }
      }
      total /= wsum;
      *g /= wsum;
      for (int k = 1; k < F; ++k) {
        total += o.ridge * (x[k] * x[k] + x[F + k] * x[F + k]);
        (*g)[k] += 2 * o.ridge * x[k];
        (*g)[F + k] += 2 * o.ridge * x[F + k];
      }
      return total;
    };
    MinimiseLbfgs(objective, &x, lo);
    for (int k = 0; k < F; ++k) {
      m.correction[j][k] = x[k];
      m.log_var[j][k] = x[F + k];
    }
  }
  // Observation uncertainty: divergence of the corrected ellipse, eq. 8.
  std::vector<double> d(n);
  double dsum = 0;
  for (int i = 0; i < n; ++i) {
    const UncPrediction p = PredictUnc(m, samples[i].features, samples[i].fit);
    const auto e = EllipseFromOffsets(p.offsets, samples[i].q);
    d[i] = e ? NormalisedDivergence(samples[i].gt_ellipse, *e, samples[i].q) : 1;
    dsum += samples[i].weight * ObservationKlLoss(d[i], 0).value;
  }
  Eigen::VectorXd u = Eigen::VectorXd::Zero(F);
  u[0] = std::log(2 * dsum / wsum + 1e-12);
  auto obs = [&](const Eigen::VectorXd& u, Eigen::VectorXd* g) {
    g->setZero(F);
    double total = 0;
    for (int i = 0; i < n; ++i) {
      double alpha = 0;
      for (int k = 0; k < F; ++k) alpha += u[k] * z[i][k];
      const KlTerm t = ObservationKlLoss(d[i], ClampAlpha(alpha));
      total += samples[i].weight * t.value;
      for (int k = 0; k < F; ++k) (*g)[k] += samples[i].weight * t.d_alpha * z[i][k];
    }
    total /= wsum;
    *g /= wsum;
    for (int k = 1; k < F; ++k) {
      total += o.ridge * u[k] * u[k];
      (*g)[k] += 2 * o.ridge * u[k];
    }
    return total;
  };
  MinimiseLbfgs(obs, &u, lo);
  for (int k = 0; k < F; ++k) m.log_var_obs[k] = u[k];
  m.training["instances"] = n;
  m.training["ridge"] = o.ridge;
  return m;
}

std::string EncodeModel(const UncModel& m) {
  const JsonOut out("detector model");
  auto row = [&](const Features& f, const std::string& field) {
    return out.Matrix(Eigen::Map<const Eigen::Matrix<double, 1, kNumFeatures>>(f.data()), field);
  };
  Json j;
  j["format"] = kModelFormat;
  j["method"] = "ellipse-unc";
  j["features"] = Json::array();
  for (const char* name : kFeatureNames) j["features"].push_back(name);
  j["mean"] = row(m.mean, "mean");
  j["scale"] = row(m.scale, "scale");
  j["correction"] = Json::array();
  j["log_var"] = Json::array();
  for (int k = 0; k < 6; ++k) {
    j["correction"].push_back(row(m.correction[k], "correction"));
    j["log_var"].push_back(row(m.log_var[k], "log_var"));
  }
  j["log_var_obs"] = row(m.log_var_obs, "log_var_obs");
  j["training"] = m.training;
  return j.dump(1) + "\n";
}

UncModel DecodeModel(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  JsonReader r(root, file);
  if (r.String("format") != kModelFormat) {
    throw r.Bad("format", std::string("expected \"") + kModelFormat + "\"");
  }
  if (r.String("method") != "ellipse-unc") {
    throw r.Bad("method", "expected \"ellipse-unc\"");
  }
  r.Has("features");
  const Json& names = root.at("features");
  if (!names.is_array() || names.size() != kNumFeatures) {
    throw r.Bad("features", "expected the " + std::to_string(kNumFeatures) +
                                " feature names of this occbench version");
  }
  for (int k = 0; k < kNumFeatures; ++k) {
    if (names[k] != kFeatureNames[k]) {
      throw r.Bad("features", "feature " + std::to_string(k) + " is " + names[k].dump() +
                                  ", expected \"" + kFeatureNames[k] + "\"");
    }
  }
  auto read = [](JsonReader& rd, const std::string& key) {
    const std::vector<double> v = rd.Numbers(key, kNumFeatures);
    Features f;
    std::copy(v.begin(), v.end(), f.begin());
    return f;
  };
  UncModel m;
  m.mean = read(r, "mean");
  m.scale = read(r, "scale");
  for (int k = 0; k < kNumFeatures; ++k) {
    if (!(m.scale[k] > 0)) throw r.Bad("scale", "expected positive scales");
  }
  m.log_var_obs = read(r, "log_var_obs");
  for (const char* key : {"correction", "log_var"}) {
    r.Has(key);
    const Json& rows = root.at(key);
    if (!rows.is_array() || rows.size() != 6) {
      throw r.Bad(key, "expected 6 rows of " + std::to_string(kNumFeatures));
    }
    for (int j = 0; j < 6; ++j) {
      const Json wrap = {{"row", rows[j]}};
      JsonReader rr(wrap, file, std::string(key) + "[" + std::to_string(j) + "]");
      (std::string(key) == "correction" ? m.correction : m.log_var)[j] = read(rr, "row");
    }
  }
  if (r.Has("training")) m.training = root.at("training");
  r.CheckNoUnknownKeys();
  return m;
}

UncModel ReadModel(const std::filesystem::path& path) {
  return DecodeModel(ReadFileBytes(path), path.string());
}

void WriteModel(const std::filesystem::path& path, const UncModel& m) {
  WriteFileAtomic(path, EncodeModel(m));
}

}  // namespace occ
