// The adaptive torque controller's parameters (adaptive_torque.hpp): K_p in use, the internal
// model's sizes and the checks of validate(). Set-up code, compiled apart from the controller's
// per-step code (the COLD group, CMakeLists.txt).
#include "nhtrack/control/adaptive_torque.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <string>
#include <utility>

#include "nhtrack/core/error.hpp"

namespace nhtrack {
namespace {

// the checks' matrices: at most 4 x 4, held in place (no heap, also on a board)
using MatQ = Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;
using VecQ = Eigen::Matrix<real, Eigen::Dynamic, 1, 0, 4, 1>;

template <class M>
std::string matrix_text(const M& m) {
  // (strings only: no iostreams, which a board need not link)
  std::string out = "[";
  for (int i = 0; i < m.rows(); ++i) {
    out += i ? ", [" : "[";
    for (int j = 0; j < m.cols(); ++j) out.append(j ? ", " : "").append(format_number(m(i, j)));
    out += "]";
  }
  return out + "]";
}

template <class V>
std::string list_text(const V& v, int n) {
  std::string out = "[";
  for (int i = 0; i < n; ++i) out += (i ? ", " : "") + format_number(v(i));
  return out + "]";
}

template <class M>
void require_finite(const M& m, const std::string& field) {
  if (!m.allFinite()) NHTRACK_THROW(InvalidInput(field, matrix_text(m), "all entries must be finite"));
}

void require_spd(const MatQ& m, const std::string& field) {
  require_finite(m, field);
  const real scale = m.cwiseAbs().maxCoeff();
  if (!((m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale))
    NHTRACK_THROW(InvalidInput(field, matrix_text(m), "must be symmetric"));
  Eigen::SelfAdjointEigenSolver<MatQ> es(m);
  if (!(es.eigenvalues().minCoeff() > 0.0))
    NHTRACK_THROW(InvalidInput(field, matrix_text(m),
                       "must be positive definite (smallest eigenvalue " +
                           format_number(es.eigenvalues().minCoeff()) + ")"));
}

}  // namespace

Mat2 AdaptiveTorqueParams::effective_kp() const {
  if (bandwidth_rad_per_s > 0.0)
    return bandwidth_rad_per_s * Vec2(nominal_mass_kg, nominal_yaw_inertia_kg_m2).asDiagonal();
  return kp;
}

namespace {

Vec2 box_around(real nominal) {
  if (!(std::isfinite(nominal) && nominal > 0.0)) return Vec2::Constant(std::numeric_limits<real>::quiet_NaN());
  return Vec2(nominal / 3.0, 3.0 * nominal);
}

}  // namespace

Vec2 AdaptiveTorqueParams::effective_projection_mass_kg() const {
  return projection_mass_kg.hasNaN() ? box_around(nominal_mass_kg) : projection_mass_kg;
}

Vec2 AdaptiveTorqueParams::effective_projection_yaw_inertia_kg_m2() const {
  return projection_yaw_inertia_kg_m2.hasNaN() ? box_around(nominal_yaw_inertia_kg_m2)
                                               : projection_yaw_inertia_kg_m2;
}

Vec4 AdaptiveTorqueParams::effective_theta0() const {
  if (!robust.theta0.head(num_params()).hasNaN() || std::isnan(nominal_mass_kg) ||
      std::isnan(nominal_yaw_inertia_kg_m2))
    return robust.theta0;
  Vec4 t = Vec4::Zero();
  t(0) = nominal_mass_kg;
  t(1) = nominal_yaw_inertia_kg_m2;
  return t;
}

namespace {

void validate_bandwidth(const AdaptiveTorqueParams& p, const std::string& pf) {
  const real bw = p.bandwidth_rad_per_s;
  if (!(std::isfinite(bw) && bw >= 0.0))
    NHTRACK_THROW(InvalidInput(pf + ".bandwidth_rad_per_s", format_number(bw),
                       "must be finite and > 0 (or absent: kp is used)"));
  const std::pair<const char*, real> nominals[2] = {
      {"nominal_mass_kg", p.nominal_mass_kg},
      {"nominal_yaw_inertia_kg_m2", p.nominal_yaw_inertia_kg_m2}};
  for (const auto& [key, v] : nominals) {
    const std::string field = pf + "." + key;
    if (bw > 0.0) {
      if (std::isnan(v))
        NHTRACK_THROW(InvalidInput(field, "(missing)",
                           "is required when " + pf +
                               ".bandwidth_rad_per_s is set (K_p = bandwidth_rad_per_s * "
                               "diag(nominal_mass_kg, nominal_yaw_inertia_kg_m2))"));
      if (!(std::isfinite(v) && v > 0.0))
        NHTRACK_THROW(InvalidInput(field, format_number(v), "must be finite and > 0"));
    } else if (!std::isnan(v) && (p.estimator.type != EstimatorType::kGradient || p.projection ||
                                   p.robust.leakage != Leakage::kNone)) {
      // the scale of composite's and least_squares' defaults (estimator.hpp), and of the
      // projection boxes and the leakage's theta0 when they are not given
      if (!(std::isfinite(v) && v > 0.0))
        NHTRACK_THROW(InvalidInput(field, format_number(v), "must be finite and > 0"));
    } else if (!std::isnan(v)) {
      NHTRACK_THROW(InvalidInput(
          field, format_number(v),
          "is used only with " + pf +
              ".bandwidth_rad_per_s (K_p = bandwidth_rad_per_s * diag(nominal_mass_kg, "
              "nominal_yaw_inertia_kg_m2)), with estimator.type composite or least_squares, or "
              "with projection or a leakage (the scale of their defaults); set one of them or "
              "remove this key"));
    }
  }
}

void validate_projection(const AdaptiveTorqueParams& p, const std::string& pf) {
  if (!p.projection) return;
  const int np = p.num_params();
  struct Box {
    const char* key;
    const char* symbol;
    const Vec2& range;
    int index;
  };
  const Vec2 mass = p.effective_projection_mass_kg(), inertia = p.effective_projection_yaw_inertia_kg_m2();
  const Box boxes[2] = {{"mass_kg", "M_hat", mass, 0}, {"yaw_inertia_kg_m2", "I_hat", inertia, 1}};
  for (const Box& b : boxes) {
    const std::string field = pf + ".projection." + b.key;
    const std::string text = list_text(b.range, 2);
    if (b.range.hasNaN())
      NHTRACK_THROW(InvalidInput(field, "(missing)",
                         "is required when " + pf + ".projection.enabled is true ([min, max]), unless " + pf +
                             (b.index == 0 ? ".nominal_mass_kg" : ".nominal_yaw_inertia_kg_m2") +
                             " is given (the box is then [nominal / 3, 3 nominal])"));
    if (!(b.range.allFinite() && b.range(0) < b.range(1)))
      NHTRACK_THROW(InvalidInput(field, text, "must be [min, max] with finite min < max"));
    const real x0 = p.theta_hat0(b.index);
    if (!(x0 >= b.range(0) && x0 <= b.range(1)))
      NHTRACK_THROW(InvalidInput(
          pf + ".theta_hat0", list_text(p.theta_hat0, np),
          std::string(b.symbol) + "(0) = " + format_number(x0) + " is outside " + field + " = " +
              text + "; the projection keeps the estimate in its box, so it must start there"));
  }
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < np; ++j)
      if (j != i && (p.gamma(i, j) != 0.0 || p.gamma(j, i) != 0.0))
        NHTRACK_THROW(InvalidInput(pf + ".gamma", matrix_text(p.gamma.topLeftCorner(np, np)),
                           "must not couple M or I with another parameter when projection is "
                           "enabled (the projection works per coordinate; see docs/derivation.md)"));
}

void validate_robust(const AdaptiveTorqueParams& p, const std::string& pf) {
  const WheelFrictionModel& w = p.wheel_friction;
  if (w.enabled) {
    if (p.model_friction)
      NHTRACK_THROW(InvalidInput(pf + ".wheel_friction.enabled", "true",
                         "cannot be combined with " + pf +
                             ".model_friction: true (both use Theta_hat[2], Theta_hat[3])"));
    if (!(std::isfinite(w.sign_smoothing_rad_per_s) && w.sign_smoothing_rad_per_s > 0.0))
      NHTRACK_THROW(InvalidInput(pf + ".wheel_friction.sign_smoothing_rad_per_s",
                         format_number(w.sign_smoothing_rad_per_s), "must be finite and > 0"));
  }
  const RobustAdaptation& r = p.robust;
  const bool needs_geometry = w.enabled || r.dead_zone_m_per_s > 0.0 ||
                              r.leakage == Leakage::kEModification;
  if (needs_geometry && !(std::isfinite(p.wheel_radius_m) && p.wheel_radius_m > 0.0 &&
                          std::isfinite(p.half_track_m) && p.half_track_m > 0.0))
    NHTRACK_THROW(InvalidInput(pf, "(no geometry)",
                       "wheel_friction, robust.dead_zone_m_per_s and e_modification need the "
                       "robot's wheel_radius_m and half_track_m (with_geometry)"));
  const std::string rf = pf + ".robust.";
  const std::pair<const char*, real> nonneg[4] = {
      {"sigma_per_s", r.sigma_per_s},
      {"e_modification_per_m", r.e_modification_per_m},
      {"dead_zone_m_per_s", r.dead_zone_m_per_s},
      {"regressor_velocity_time_constant_s", r.regressor_velocity_time_constant_s}};
  for (const auto& [key, v] : nonneg)
    if (!(std::isfinite(v) && v >= 0.0))
      NHTRACK_THROW(InvalidInput(rf + key, format_number(v), "must be finite and >= 0"));
  if (!(r.excitation_threshold.allFinite() && (r.excitation_threshold.array() >= 0.0).all()))
    NHTRACK_THROW(InvalidInput(rf + "excitation_threshold", list_text(r.excitation_threshold, 2),
                       "must be [a_v m/s^2, a_w rad/s^2], finite and >= 0"));
  const int np = p.num_params();
  if (r.leakage == Leakage::kNone) {
    if (r.sigma_per_s > 0.0 || r.e_modification_per_m > 0.0)
      NHTRACK_THROW(InvalidInput(rf + (r.sigma_per_s > 0.0 ? "sigma_per_s" : "e_modification_per_m"),
                         format_number(r.sigma_per_s > 0.0 ? r.sigma_per_s : r.e_modification_per_m),
                         "is used only with " + rf + "leakage: sigma or e_modification"));
    return;
  }
  const bool sigma = r.leakage == Leakage::kSigma;
  const real rate = sigma ? r.sigma_per_s : r.e_modification_per_m;
  if (!(rate > 0.0))
    NHTRACK_THROW(InvalidInput(rf + (sigma ? "sigma_per_s" : "e_modification_per_m"),
                       rate == 0.0 ? "(missing)" : format_number(rate),
                       std::string("must be > 0 with ") + rf + "leakage: " +
                           (sigma ? "sigma" : "e_modification")));
  if (sigma ? r.e_modification_per_m > 0.0 : r.sigma_per_s > 0.0)
    NHTRACK_THROW(InvalidInput(rf + (sigma ? "e_modification_per_m" : "sigma_per_s"),
                       format_number(sigma ? r.e_modification_per_m : r.sigma_per_s),
                       std::string("is not used with ") + rf + "leakage: " +
                           (sigma ? "sigma" : "e_modification")));
  const Vec4 theta0 = p.effective_theta0();
  if (theta0.head(np).hasNaN())
    NHTRACK_THROW(InvalidInput(rf + "theta0", "(missing)",
                       "is required with a leakage: the nominal estimate it pulls toward (" +
                           std::to_string(np) + " entries, not 0 unless 0 is nominal), unless " + pf +
                           ".nominal_mass_kg and nominal_yaw_inertia_kg_m2 are given (theta0 is then (M_nom, "
                           "I_nom, 0, 0))"));
  if (!theta0.head(np).allFinite())
    NHTRACK_THROW(InvalidInput(rf + "theta0", list_text(theta0, np), "all entries must be finite"));
}

void validate_internal_model(const AdaptiveTorqueParams& p, const std::string& pf) {
  const int q = p.q();
  if (!(q >= 1 && q <= 4))
    NHTRACK_THROW(InvalidInput(pf + ".e", std::to_string(q) + " x " + std::to_string(q),
                       "the internal model must have 1 to 4 states (E is q x q)"));
  const MatQ pq = p.p.topLeftCorner(q, q), eq = p.e.topLeftCorner(q, q);
  require_spd(pq, pf + ".p");
  require_finite(eq, pf + ".e");
  if (eq.cwiseAbs().maxCoeff() > kMaxDisturbanceFrequency_rad_per_s)
    NHTRACK_THROW(InvalidInput(pf + ".e", matrix_text(eq),
                       "entries must be within +/- " + format_number(kMaxDisturbanceFrequency_rad_per_s) +
                           " 1/s (the integrator resolves the internal model's fastest mode)"));
  require_finite(p.f.leftCols(q), pf + ".f");
  require_finite(VecQ(p.tau_m_hat0.head(q)), pf + ".tau_m_hat0");
  // the padding beyond q (set_internal_model) must be inert
  Mat4 pad_p = Mat4::Identity();
  pad_p.topLeftCorner(q, q) = pq;
  Mat4 pad_e = Mat4::Zero();
  pad_e.topLeftCorner(q, q) = eq;
  if (p.p != pad_p || p.e != pad_e || (p.f.rightCols(4 - q).array() != 0.0).any() ||
      (p.tau_m_hat0.tail(4 - q).array() != 0.0).any())
    NHTRACK_THROW(InvalidInput(pf + ".e", matrix_text(eq),
                       "E, F, P and tau_m_hat0 must all have the internal model's size q = " +
                           std::to_string(q) + " (padding beyond q must be 0, P's identity)"));
  const MatQ sym = pq * eq + eq.transpose() * pq;
  Eigen::SelfAdjointEigenSolver<MatQ> es(sym);
  const real top = es.eigenvalues().maxCoeff();
  if (top > 1e-12 * (1.0 + sym.cwiseAbs().maxCoeff()))
    NHTRACK_THROW(InvalidInput(pf + ".e", matrix_text(eq),
                       "P E + E^T P must be negative semidefinite (largest eigenvalue " +
                           format_number(top) + ")"));
}

}  // namespace

AdaptiveTorqueParams AdaptiveTorqueParams::with_geometry(real radius_m,
                                                         real track_m) const {
  AdaptiveTorqueParams q = *this;
  q.wheel_radius_m = radius_m;
  q.half_track_m = track_m;
  return q;
}

void AdaptiveTorqueParams::set_internal_model(const MatX& e_q, const MatX& f_q,
                                              const MatX& p_q,
                                              const VecX& tau0_q, const char* prefix) {
  const std::string pf(prefix);
  const auto dims = [](const MatX& m) {
    return std::to_string(m.rows()) + " x " + std::to_string(m.cols());
  };
  const long q = e_q.rows();
  if (!(q >= 1 && q <= 4 && e_q.cols() == q))
    NHTRACK_THROW(InvalidInput(pf + ".e", dims(e_q), "must be square, q x q with q from 1 to 4 (the internal model's size)"));
  if (f_q.rows() != 2 || f_q.cols() != q)
    NHTRACK_THROW(InvalidInput(pf + ".f", dims(f_q), "must be 2 x q = 2 x " + std::to_string(q) + " (q is the size of " + pf + ".e)"));
  if (p_q.rows() != q || p_q.cols() != q)
    NHTRACK_THROW(InvalidInput(pf + ".p", dims(p_q), "must be q x q = " + std::to_string(q) + " x " + std::to_string(q) + " (q is the size of " + pf + ".e)"));
  if (tau0_q.size() != q)
    NHTRACK_THROW(InvalidInput(pf + ".tau_m_hat0", std::to_string(tau0_q.size()) + " entries",
                       "must have q = " + std::to_string(q) + " entries (q is the size of " + pf + ".e)"));
  internal_model_size = static_cast<int>(q);
  e.setZero();
  e.topLeftCorner(q, q) = e_q;
  f.setZero();
  f.leftCols(q) = f_q;
  p.setIdentity();
  p.topLeftCorner(q, q) = p_q;
  tau_m_hat0.setZero();
  tau_m_hat0.head(q) = tau0_q;
}

void AdaptiveTorqueParams::validate(const char* prefix) const {
  const std::string pf(prefix);
  const int np = num_params();
  // without exceptions a failed check returns from its helper: stop at the first (the later
  // checks may index by an invalid size)
  ErrorCapture check{ErrorCapture::Internal{}};
  validate_bandwidth(*this, pf);
  if (check.failed()) return;
  if (bandwidth_rad_per_s == 0.0) require_spd(kp, pf + ".kp");
  if (check.failed()) return;
  require_spd(gamma.topLeftCorner(np, np), pf + ".gamma");
  if (check.failed()) return;
  validate_internal_model(*this, pf);
  if (check.failed()) return;
  require_finite(theta_hat0, pf + ".theta_hat0");
  if (check.failed()) return;
  for (int i = np; i < kMaxParams; ++i) {
    if (theta_hat0(i) != 0.0)
      NHTRACK_THROW(InvalidInput(pf + ".theta_hat0", matrix_text(theta_hat0.transpose()),
                         "has " + std::to_string(kMaxParams) +
                             " entries but friction is not modelled (p = 2); give 2 entries"));
  }
  validate_projection(*this, pf);
  if (check.failed()) return;
  validate_robust(*this, pf);
  if (check.failed()) return;
  if (!std::isfinite(com_offset_m))
    NHTRACK_THROW(InvalidInput(pf + ".com_offset_m", format_number(com_offset_m), "must be finite"));
}

}  // namespace nhtrack
