// The `velocity_controller:` and `torque_controller:` sections, read and emitted.
//
// Settings that come in two forms (a bandwidth or explicit gains) may not be given both in one
// mapping. Across layers (file, then --set overrides) the later form replaces the earlier one.
// `show` emits only the form in use, and only the options that are on, so that the scenarios
// of the paper print as before.
#include <cmath>
#include <limits>

#include "nhtrack/control/derived_settings.hpp"
#include "yaml_reader.hpp"

namespace nhtrack::detail {
namespace {

const std::vector<std::string> kPaperKeys = {"k0_per_s", "k1_per_s", "epsilon", "gamma", "t0_s",
                                             "max_feedback_speed_m_per_s",
                                             "max_feedback_turn_rate_rad_per_s"};
const std::vector<std::string> kKanayamaKeys = {"kx_per_s", "ky_per_m2", "ktheta_per_m"};
const std::vector<std::string> kFinalApproachKeys = {"final_approach", "handover", "polar"};
const std::vector<std::string> kPolarGainKeys = {"k_rho_per_s", "k_alpha_per_s", "h"};

std::vector<std::string> join(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

double positive_number(Reader& r, const YAML::Node& v, const std::string& path) {
  const double x = r.number(v, path);
  if (!(std::isfinite(x) && x > 0.0)) r.fail(v, path, node_text(v), "must be finite and > 0");
  return x;
}

void read_polar(Reader& r, const YAML::Node& n, const std::string& f, PolarControllerParams& p) {
  if (n.IsMap() && n["bandwidth_rad_per_s"]) {
    for (const auto& k : kPolarGainKeys)
      if (n[k])
        r.fail(n["bandwidth_rad_per_s"], f + ".bandwidth_rad_per_s",
               node_text(n["bandwidth_rad_per_s"]),
               "cannot be given together with " + f + "." + k +
                   " (the bandwidth sets k_rho_per_s, k_alpha_per_s and h)");
  }
  r.map(n, f,
        join({"bandwidth_rad_per_s", "direction", "regularization_m", "max_heading_rad",
              "shuffle_period_s", "lateral_tolerance_m"},
             kPolarGainKeys),
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "direction") {
            const std::string d = r.choice(v, path, {"forward", "reverse", "auto"});
            p.direction = d == "forward"   ? ApproachDirection::kForward
                          : d == "reverse" ? ApproachDirection::kReverse
                                           : ApproachDirection::kAuto;
            return;
          }
          if (k == "bandwidth_rad_per_s") {
            p.bandwidth_rad_per_s = positive_number(r, v, path);
            return;
          }
          if (k == "regularization_m") {
            p.regularization_m = r.number(v, path);
            return;
          }
          if (k == "max_heading_rad") {
            p.max_heading_rad = r.number(v, path);
            if (!(std::isfinite(p.max_heading_rad) && p.max_heading_rad >= 0.0 &&
                  p.max_heading_rad < kPi / 2))
              r.fail(v, path, node_text(v), "must be in [0, pi/2) (0 = off)");
            return;
          }
          if (k == "shuffle_period_s") {
            p.shuffle_period_s = positive_number(r, v, path);
            return;
          }
          if (k == "lateral_tolerance_m") {
            p.lateral_tolerance_m = r.number(v, path);
            if (!(std::isfinite(p.lateral_tolerance_m) && p.lateral_tolerance_m >= 0.0))
              r.fail(v, path, node_text(v), "must be finite and >= 0");
            return;
          }

          if (p.bandwidth_rad_per_s > 0.0) {
            // switching from a bandwidth (earlier layer) to gains: start from its gains
            p.k_rho_per_s = p.gain_rho_per_s();
            p.k_alpha_per_s = p.gain_alpha_per_s();
            p.h = p.gain_h();
            p.bandwidth_rad_per_s = 0.0;
          }
          const double x = r.number(v, path);
          if (k == "k_rho_per_s") p.k_rho_per_s = x;
          else if (k == "k_alpha_per_s") p.k_alpha_per_s = x;
          else p.h = x;
        });
}

void read_handover(Reader& r, const YAML::Node& n, const std::string& f, HandoverParams& h) {
  r.map(n, f, {"delay_s", "blend_s"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          const double x = r.number(v, path);
          if (k == "delay_s") h.delay_s = x;
          else h.blend_s = x;
        });
}

void read_projection(Reader& r, const YAML::Node& n, const std::string& f,
                     AdaptiveTorqueParams& p) {
  r.map(n, f, {"enabled", "mass_kg", "yaw_inertia_kg_m2"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "enabled") {
            p.projection = r.boolean(v, path);
            return;
          }
          const auto b = r.numbers(v, path, {2});
          (k == "mass_kg" ? p.projection_mass_kg : p.projection_yaw_inertia_kg_m2) =
              Vec2(b[0], b[1]);
        });
}

void read_wheel_friction(Reader& r, const YAML::Node& n, const std::string& f,
                         AdaptiveTorqueParams& p) {
  r.map(n, f, {"enabled", "sign_smoothing_rad_per_s"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "enabled") {
            p.wheel_friction.enabled = r.boolean(v, path);
            if (!p.wheel_friction.enabled && !p.model_friction) p.theta_hat0.tail<2>().setZero();
          } else {
            p.wheel_friction.sign_smoothing_rad_per_s = r.number(v, path);
          }
        });
}

// `auto`: the setting derived (nhtrack/control/derived_settings.hpp)
bool is_auto(Reader& r, const YAML::Node& v, const std::string& path) {
  if (!(v.IsScalar() && v.Scalar() == "auto")) return false;
  r.note(path, v);  // a derivation's error is located here
  return true;
}

void read_robust(Reader& r, const YAML::Node& n, const std::string& f, AdaptiveTorqueParams& p) {
  RobustAdaptation& a = p.robust;
  r.map(n, f,
        {"leakage", "sigma_per_s", "e_modification_per_m", "theta0", "dead_zone_m_per_s",
         "excitation_threshold", "regressor_velocity_time_constant_s"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "leakage") {
            const std::string c = r.choice(v, path, {"none", "sigma", "e_modification"});
            a.leakage = c == "none"    ? Leakage::kNone
                        : c == "sigma" ? Leakage::kSigma
                                       : Leakage::kEModification;
          } else if (k == "theta0") {
            const int np = p.num_params();
            const auto t = r.numbers(v, path, {static_cast<std::size_t>(np)});
            a.theta0.setConstant(std::numeric_limits<double>::quiet_NaN());
            for (int i = 0; i < np; ++i) a.theta0(i) = t[static_cast<std::size_t>(i)];
          } else if (k == "excitation_threshold") {
            p.excitation_threshold_auto = is_auto(r, v, path);
            if (p.excitation_threshold_auto) return;
            const auto t = r.numbers(v, path, {2});
            a.excitation_threshold = Vec2(t[0], t[1]);
          } else if (k == "regressor_velocity_time_constant_s" && is_auto(r, v, path)) {
            p.regressor_velocity_time_constant_auto = true;
          } else {
            if (k == "regressor_velocity_time_constant_s") p.regressor_velocity_time_constant_auto = false;
            const double x = r.number(v, path);
            if (k == "sigma_per_s") a.sigma_per_s = x;
            else if (k == "e_modification_per_m") a.e_modification_per_m = x;
            else if (k == "dead_zone_m_per_s") a.dead_zone_m_per_s = x;
            else a.regressor_velocity_time_constant_s = x;
          }
        });
}

void read_estimator(Reader& r, const YAML::Node& n, const std::string& f, AdaptiveTorqueParams& p) {
  EstimatorParams& e = p.estimator;
  r.map(n, f,
        {"type", "filter_time_constant_s", "prediction_gain_s_per_kg", "prediction_gain_yaw_s_per_kg_m2",
         "forgetting_rate_per_s", "initial_information_s", "max_gain_ratio", "identification_window_s",
         "min_excitation", "hold_unexcited", "torque_lag_s"},
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          if (k == "type") {
            const std::string c = r.choice(v, path, {"gradient", "composite", "least_squares"});
            e.type = c == "gradient"    ? EstimatorType::kGradient
                     : c == "composite" ? EstimatorType::kComposite
                                        : EstimatorType::kLeastSquares;
            return;
          }
          if (k == "hold_unexcited") {
            e.hold_unexcited = r.boolean(v, path) ? 1 : 0;
            return;
          }
          const double x = r.number(v, path);
          if (k == "filter_time_constant_s" || k == "initial_information_s" || k == "identification_window_s") {
            if (!(std::isfinite(x) && x > 0.0)) r.fail(v, path, node_text(v), "must be finite and > 0 [s]");
          } else if (k == "min_excitation") {
            if (!(std::isfinite(x) && x > 0.0)) r.fail(v, path, node_text(v), "must be finite and > 0");
          } else if (k == "filter_time_constant_s" || k == "initial_information_s") {
            if (!(std::isfinite(x) && x > 0.0)) r.fail(v, path, node_text(v), "must be finite and > 0 [s]");
          } else if (k == "torque_lag_s") {
            if (!(std::isfinite(x) && x >= 0.0 && x <= 1.0)) r.fail(v, path, node_text(v), "must be within [0, 1] s");
          } else if (k == "max_gain_ratio") {
            if (!(std::isfinite(x) && x >= 1.0)) r.fail(v, path, node_text(v), "must be finite and >= 1");
          } else if (!(std::isfinite(x) && x >= 0.0)) {
            r.fail(v, path, node_text(v), "must be finite and >= 0");
          }
          if (k == "filter_time_constant_s") e.filter_time_constant_s = x;
          else if (k == "prediction_gain_s_per_kg") e.prediction_gain_s_per_kg = x;
          else if (k == "prediction_gain_yaw_s_per_kg_m2") e.prediction_gain_yaw_s_per_kg_m2 = x;
          else if (k == "forgetting_rate_per_s") e.forgetting_rate_per_s = x;
          else if (k == "initial_information_s") e.initial_information_s = x;
          else if (k == "identification_window_s") e.identification_window_s = x;
          else if (k == "min_excitation") e.min_excitation = x;
          else if (k == "torque_lag_s") e.torque_lag_s = x;
          else e.max_gain_ratio = x;
        });
}

}  // namespace

void read_velocity_controller(Reader& r, const YAML::Node& n, const std::string& f,
                              VelocityControllerSpec& s) {
  if (n.IsMap() && n["type"]) {
    const std::string t = r.choice(n["type"], f + ".type", {"paper", "kanayama", "polar"});
    s.kind = t == "paper"      ? VelocityControllerKind::kPaper
             : t == "kanayama" ? VelocityControllerKind::kKanayama
                               : VelocityControllerKind::kPolar;
  }
  std::vector<std::string> keys = {"type"};
  if (s.kind == VelocityControllerKind::kPaper)
    keys = join(join(keys, kPaperKeys), kFinalApproachKeys);
  else if (s.kind == VelocityControllerKind::kKanayama)
    keys = join(join(keys, kKanayamaKeys), kFinalApproachKeys);
  else
    keys.push_back("polar");
  r.map(n, f, keys, [&](const std::string& k, const YAML::Node& v, const std::string& path) {
    if (k == "type") return;
    if (k == "final_approach") {
      s.final_approach = r.choice(v, path, {"none", "polar"}) == "none" ? FinalApproach::kNone
                                                                        : FinalApproach::kPolar;
      return;
    }
    if (k == "polar") return read_polar(r, v, path, s.polar);
    if (k == "handover") return read_handover(r, v, path, s.handover);
    const double x = r.number(v, path);
    if (k == "k0_per_s")
      s.paper.k0_per_s = x;
    else if (k == "k1_per_s")
      s.paper.k1_per_s = x;
    else if (k == "epsilon")
      s.paper.epsilon = x;
    else if (k == "gamma")
      s.paper.gamma = x;
    else if (k == "t0_s")
      s.paper.t0_s = x;
    else if (k == "max_feedback_speed_m_per_s")
      s.paper.max_feedback_speed_m_per_s = x;
    else if (k == "max_feedback_turn_rate_rad_per_s")
      s.paper.max_feedback_turn_rate_rad_per_s = x;
    else if (k == "kx_per_s")
      s.kanayama.kx_per_s = x;
    else if (k == "ky_per_m2")
      s.kanayama.ky_per_m2 = x;
    else
      s.kanayama.ktheta_per_m = x;
  });
}

void read_torque(Reader& r, const YAML::Node& n, const std::string& f, AdaptiveTorqueParams& p) {
  static const std::vector<std::string> kTorqueKeys = {
      "adaptive", "model_friction", "kp",         "bandwidth_rad_per_s", "nominal_mass_kg",
      "nominal_yaw_inertia_kg_m2", "gamma", "p", "e", "f", "theta_hat0", "tau_m_hat0",
      "projection", "wheel_friction", "robust", "estimator", "com_offset_m",
      "adaptation_frequency_rad_per_s"};
  // a misspelt key is named before any check that reads the keys it may have meant
  r.unknown_keys(n, f, kTorqueKeys);
  if (n.IsMap() && n["kp"] && n["bandwidth_rad_per_s"])
    r.fail(n["bandwidth_rad_per_s"], f + ".bandwidth_rad_per_s",
           node_text(n["bandwidth_rad_per_s"]),
           "cannot be given together with " + f +
               ".kp (K_p is either bandwidth_rad_per_s * diag(nominal_mass_kg, "
               "nominal_yaw_inertia_kg_m2) or kp)");
  // the number of parameters first, whatever the order of the keys (gamma, theta_hat0 and
  // robust.theta0 have p entries)
  if (n.IsMap()) {
    if (n["model_friction"]) p.model_friction = r.boolean(n["model_friction"], f + ".model_friction");
    const YAML::Node wf = n["wheel_friction"];
    if (wf && wf.IsMap() && wf["enabled"])
      p.wheel_friction.enabled = r.boolean(wf["enabled"], f + ".wheel_friction.enabled");
    // the internal model's size q from e (p, f and tau_m_hat0 have q rows or entries); a
    // layer that changes q gives all four, so that no earlier layer's 3-state p, f or
    // tau_m_hat0 is padded into a 4-state model unseen
    const YAML::Node e = n["e"];
    if (e && e.IsSequence() && (e.size() < 1 || e.size() > 4))
      r.fail(e, f + ".e", node_text(e),
             "must be q lists of q numbers, q from 1 to 4 (the internal model's size)");
    if (e && e.IsSequence() && static_cast<int>(e.size()) != p.q()) {
      const int q = static_cast<int>(e.size());
      for (const char* key : {"f", "p", "tau_m_hat0"})
        if (!n[key])
          r.fail(e, f + "." + key, "(missing)",
                 "is required when " + f + ".e changes the internal model's size to q = " +
                     std::to_string(q) + " (E q x q, F 2 x q, P q x q, tau_m_hat0 q entries)");
      p.internal_model_size = q;
      p.e.setZero();
      p.f.setZero();
      p.p.setIdentity();
      p.tau_m_hat0.setZero();
    }
  }
  r.map(n, f, kTorqueKeys,
        [&](const std::string& k, const YAML::Node& v, const std::string& path) {
          const int np = p.num_params();
          const int q = p.q();
          if (k == "adaptive")
            p.adaptive = r.boolean(v, path);
          else if (k == "model_friction") {
            p.model_friction = r.boolean(v, path);
            if (!p.model_friction && !p.wheel_friction.enabled) p.theta_hat0.tail<2>().setZero();
          } else if (k == "kp") {
            // explicit gains replace a bandwidth given in an earlier layer
            p.kp = r.square(v, path, 2);
            // the nominals of an earlier layer's bandwidth go with it (they may stay, as the
            // estimator's scale, where no bandwidth set them)
            if (p.bandwidth_rad_per_s > 0.0)
              p.nominal_mass_kg = p.nominal_yaw_inertia_kg_m2 = std::numeric_limits<double>::quiet_NaN();
            p.bandwidth_rad_per_s = 0.0;
          } else if (k == "bandwidth_rad_per_s")
            p.bandwidth_rad_per_s = positive_number(r, v, path);
          else if (k == "com_offset_m")
            p.com_offset_m = r.number(v, path);
          else if (k == "adaptation_frequency_rad_per_s")
            p.adaptation_frequency_rad_per_s = positive_number(r, v, path);
          else if (k == "nominal_mass_kg")
            p.nominal_mass_kg = positive_number(r, v, path);
          else if (k == "nominal_yaw_inertia_kg_m2")
            p.nominal_yaw_inertia_kg_m2 = positive_number(r, v, path);
          else if (k == "projection")
            read_projection(r, v, path, p);
          else if (k == "wheel_friction")
            read_wheel_friction(r, v, path, p);
          else if (k == "robust")
            read_robust(r, v, path, p);
          else if (k == "estimator")
            read_estimator(r, v, path, p);
          else if (k == "gamma") {
            p.gamma_auto = is_auto(r, v, path);
            if (p.gamma_auto) return;
            // numbers replace an earlier layer's auto, and the frequency that sized it (as kp
            // replaces a bandwidth); given in this same mapping, it is still refused
            if (!n["adaptation_frequency_rad_per_s"])
              p.adaptation_frequency_rad_per_s = std::numeric_limits<double>::quiet_NaN();
            p.gamma = Mat4::Identity();
            p.gamma.topLeftCorner(np, np) = r.square(v, path, np);
          } else if (k == "p") {
            p.p.setIdentity();
            p.p.topLeftCorner(q, q) = r.square(v, path, q);
          } else if (k == "e") {
            p.e.setZero();
            p.e.topLeftCorner(q, q) = r.rect(v, path, q, q);
          } else if (k == "f") {
            p.f.setZero();
            p.f.leftCols(q) = r.rect(v, path, 2, q);
          } else if (k == "theta_hat0") {
            const auto t = r.numbers(v, path, {static_cast<std::size_t>(np)});
            p.theta_hat0.setZero();
            for (int i = 0; i < np; ++i) p.theta_hat0(i) = t[static_cast<std::size_t>(i)];
          } else {
            const auto t = r.numbers(v, path, {static_cast<std::size_t>(q)});
            p.tau_m_hat0.setZero();
            for (int i = 0; i < q; ++i) p.tau_m_hat0(i) = t[static_cast<std::size_t>(i)];
          }
        });
}

namespace {
void emit_polar(YAML::Emitter& em, const PolarControllerParams& p) {
  em << YAML::Key << "polar" << YAML::Value << YAML::BeginMap;
  if (p.bandwidth_rad_per_s > 0.0) {
    emit_num(em, "bandwidth_rad_per_s", p.bandwidth_rad_per_s);
  } else {
    emit_num(em, "k_rho_per_s", p.k_rho_per_s);
    emit_num(em, "k_alpha_per_s", p.k_alpha_per_s);
    emit_num(em, "h", p.h);
  }
  emit_num(em, "regularization_m", p.regularization_m);
  em << YAML::Key << "direction" << YAML::Value << to_string(p.direction);
  if (p.max_heading_rad > 0.0) {  // only when on, so that show prints as before
    emit_num(em, "max_heading_rad", p.max_heading_rad);
    emit_num(em, "shuffle_period_s", p.shuffle_period_s);
    emit_num(em, "lateral_tolerance_m", p.band_m());
  }
  em << YAML::EndMap;
}
}  // namespace

void emit_velocity_controller(YAML::Emitter& em, const VelocityControllerSpec& vc) {
  em << YAML::Key << "velocity_controller" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "type" << YAML::Value << to_string(vc.kind);
  if (vc.kind == VelocityControllerKind::kPaper) {
    emit_num(em, "k0_per_s", vc.paper.k0_per_s);
    emit_num(em, "k1_per_s", vc.paper.k1_per_s);
    emit_num(em, "epsilon", vc.paper.epsilon);
    emit_num(em, "gamma", vc.paper.gamma);
    emit_num(em, "t0_s", vc.paper.t0_s);
    if (std::isfinite(vc.paper.max_feedback_speed_m_per_s))
      emit_num(em, "max_feedback_speed_m_per_s", vc.paper.max_feedback_speed_m_per_s);
    if (std::isfinite(vc.paper.max_feedback_turn_rate_rad_per_s))
      emit_num(em, "max_feedback_turn_rate_rad_per_s", vc.paper.max_feedback_turn_rate_rad_per_s);
  } else if (vc.kind == VelocityControllerKind::kKanayama) {
    emit_num(em, "kx_per_s", vc.kanayama.kx_per_s);
    emit_num(em, "ky_per_m2", vc.kanayama.ky_per_m2);
    emit_num(em, "ktheta_per_m", vc.kanayama.ktheta_per_m);
  } else {
    emit_polar(em, vc.polar);
  }
  if (vc.kind != VelocityControllerKind::kPolar && vc.final_approach != FinalApproach::kNone) {
    em << YAML::Key << "final_approach" << YAML::Value << to_string(vc.final_approach);
    em << YAML::Key << "handover" << YAML::Value << YAML::BeginMap;
    emit_num(em, "delay_s", vc.handover.delay_s);
    emit_num(em, "blend_s", vc.handover.blend_s);
    em << YAML::EndMap;
    emit_polar(em, vc.polar);
  }
  em << YAML::EndMap;
}

namespace {

// `auto` and, when it could be derived, what it is (a comment, so that the file reads back auto)
void emit_auto(YAML::Emitter& em, const char* key, bool derived, const std::string& value) {
  em << YAML::Key << key << YAML::Value << "auto";
  if (derived) em << YAML::Comment("derived: " + value);
}

std::string list_text(const Vec4& v, int n) {
  std::string t = "[";
  for (int i = 0; i < n; ++i) t += (i ? ", " : "") + format_number(v(i));
  return t + "]";
}

}  // namespace

void emit_torque_controller(YAML::Emitter& em, const AdaptiveTorqueParams& tc,
                            const ResolvedEstimator* estimator, const AdaptiveTorqueParams* derived) {
  const int np = tc.num_params();
  em << YAML::Key << "torque_controller" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "adaptive" << YAML::Value << tc.adaptive;
  em << YAML::Key << "model_friction" << YAML::Value << tc.model_friction;
  if (tc.bandwidth_rad_per_s > 0.0) {
    emit_num(em, "bandwidth_rad_per_s", tc.bandwidth_rad_per_s);
    emit_num(em, "nominal_mass_kg", tc.nominal_mass_kg);
    emit_num(em, "nominal_yaw_inertia_kg_m2", tc.nominal_yaw_inertia_kg_m2);
  } else {
    emit_matrix(em, "kp", tc.kp);
    // the scale of the estimator's, the boxes' and theta0's defaults without a bandwidth
    if (!std::isnan(tc.nominal_mass_kg)) emit_num(em, "nominal_mass_kg", tc.nominal_mass_kg);
    if (!std::isnan(tc.nominal_yaw_inertia_kg_m2))
      emit_num(em, "nominal_yaw_inertia_kg_m2", tc.nominal_yaw_inertia_kg_m2);
  }
  emit_num(em, "com_offset_m", tc.com_offset_m);
  if (tc.gamma_auto) {
    emit_auto(em, "gamma", derived != nullptr, derived ? "diagonal " + list_text(derived->gamma.diagonal(), np) : "");
    emit_num(em, "adaptation_frequency_rad_per_s",
             std::isnan(tc.adaptation_frequency_rad_per_s) ? kDefaultAdaptationFrequencyRadPerS
                                                           : tc.adaptation_frequency_rad_per_s);
  } else {
    emit_matrix(em, "gamma", Eigen::MatrixXd(tc.gamma.topLeftCorner(np, np)));
  }
  const int q = tc.q();
  emit_matrix(em, "p", Eigen::MatrixXd(tc.p.topLeftCorner(q, q)));
  emit_matrix(em, "e", Eigen::MatrixXd(tc.e.topLeftCorner(q, q)));
  emit_matrix(em, "f", Eigen::MatrixXd(tc.f.leftCols(q)));
  emit_vector(em, "theta_hat0", tc.theta_hat0, np);
  emit_vector(em, "tau_m_hat0", tc.tau_m_hat0, q);
  // every effective key, defaults included (issue 30); the boxes as used (derived from the
  // nominals when not given, with projection on); a box neither given nor derived is left out
  em << YAML::Key << "projection" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "enabled" << YAML::Value << tc.projection;
  const Vec2 box_m = tc.projection ? tc.effective_projection_mass_kg() : tc.projection_mass_kg;
  const Vec2 box_i = tc.projection ? tc.effective_projection_yaw_inertia_kg_m2() : tc.projection_yaw_inertia_kg_m2;
  if (box_m.allFinite()) emit_vector(em, "mass_kg", box_m, 2);
  if (box_i.allFinite()) emit_vector(em, "yaw_inertia_kg_m2", box_i, 2);
  em << YAML::EndMap;
  em << YAML::Key << "wheel_friction" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "enabled" << YAML::Value << tc.wheel_friction.enabled;
  emit_num(em, "sign_smoothing_rad_per_s", tc.wheel_friction.sign_smoothing_rad_per_s);
  em << YAML::EndMap;
  const RobustAdaptation& a = tc.robust;
  {
    em << YAML::Key << "robust" << YAML::Value << YAML::BeginMap;
    em << YAML::Key << "leakage" << YAML::Value
       << (a.leakage == Leakage::kNone    ? "none"
           : a.leakage == Leakage::kSigma ? "sigma"
                                          : "e_modification");
    if (a.leakage == Leakage::kSigma) emit_num(em, "sigma_per_s", a.sigma_per_s);
    if (a.leakage == Leakage::kEModification)
      emit_num(em, "e_modification_per_m", a.e_modification_per_m);
    if (a.leakage != Leakage::kNone) emit_vector(em, "theta0", tc.effective_theta0(), np);
    emit_num(em, "dead_zone_m_per_s", a.dead_zone_m_per_s);
    if (tc.excitation_threshold_auto)
      emit_auto(em, "excitation_threshold", derived != nullptr,
                derived ? list_text(Vec4(derived->robust.excitation_threshold(0),
                                         derived->robust.excitation_threshold(1), 0.0, 0.0), 2)
                        : "");
    else
      emit_vector(em, "excitation_threshold", a.excitation_threshold, 2);
    if (tc.regressor_velocity_time_constant_auto)
      emit_auto(em, "regressor_velocity_time_constant_s", derived != nullptr,
                derived ? format_number(derived->robust.regressor_velocity_time_constant_s) : "");
    else
      emit_num(em, "regressor_velocity_time_constant_s", a.regressor_velocity_time_constant_s);
    em << YAML::EndMap;
  }
  // the estimator with the defaults derived (when they could be: else as given)
  const EstimatorParams& e = tc.estimator;
  em << YAML::Key << "estimator" << YAML::Value << YAML::BeginMap;
  em << YAML::Key << "type" << YAML::Value << to_string(e.type);
  if (e.type != EstimatorType::kGradient) {
    const bool r = estimator != nullptr;
    auto num = [&](const char* key, real given, real resolved) {
      if (r) emit_num(em, key, resolved);
      else if (!std::isnan(given)) emit_num(em, key, given);
    };
    num("filter_time_constant_s", e.filter_time_constant_s, r ? estimator->filter_time_constant_s : 0.0);
    num("torque_lag_s", e.torque_lag_s, r ? estimator->torque_lag_s : 0.0);
    if (e.type == EstimatorType::kComposite) {
      num("prediction_gain_s_per_kg", e.prediction_gain_s_per_kg, r ? estimator->prediction_gain(0) : 0.0);
      num("prediction_gain_yaw_s_per_kg_m2", e.prediction_gain_yaw_s_per_kg_m2,
          r ? estimator->prediction_gain(1) : 0.0);
    } else {
      num("forgetting_rate_per_s", e.forgetting_rate_per_s, r ? estimator->forgetting_rate_per_s : 0.0);
      num("initial_information_s", e.initial_information_s, r ? estimator->initial_information_s : 0.0);
      num("max_gain_ratio", e.max_gain_ratio, r ? estimator->max_gain_ratio : 0.0);
    }
    num("identification_window_s", e.identification_window_s, r ? estimator->identification_window_s : 0.0);
    num("min_excitation", e.min_excitation, r ? estimator->min_excitation : 0.0);
    if (r || e.hold_unexcited != -1)
      em << YAML::Key << "hold_unexcited" << YAML::Value << (r ? estimator->hold_unexcited : e.hold_unexcited == 1);
  }
  em << YAML::EndMap;
  em << YAML::EndMap;
}

}  // namespace nhtrack::detail
