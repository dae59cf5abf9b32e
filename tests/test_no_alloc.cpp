// One controller update, one ODE right-hand side, one Sensors::sample, one fused-filter update,
// one robot-side odometry update from counts and one SampledPlant period allocate nothing:
// every operator new is counted while they run.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <new>

#include "nhtrack/control/odometry.hpp"
#include "nhtrack/control/pose_filter.hpp"
#include "nhtrack/controller.hpp"
#include "nhtrack/sensing/sensing.hpp"
#include "nhtrack/sim/closed_loop.hpp"
#include "nhtrack/sim/plant.hpp"
#include "test_util.hpp"

namespace {
std::atomic<long> g_news{0};
}

// every replaceable form is overridden so that allocation and release always pair up
// (sanitizers check that)
namespace {
void* counted(std::size_t n, std::size_t align = 0) noexcept {
  ++g_news;
  if (n == 0) n = 1;
  if (align <= alignof(std::max_align_t)) return std::malloc(n);
  return std::aligned_alloc(align, (n + align - 1) / align * align);
}
}  // namespace

void* operator new(std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = counted(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = counted(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  std::free(p);
}

using namespace nhtrack;

TEST(NoAlloc, CounterSeesAllocations) {
  const long before = g_news;
  auto* v = new std::vector<double>(100);
  delete v;
  EXPECT_GE(g_news - before, 2);
}

TEST(NoAlloc, ControllerUpdateAndRhsAllocateNothing) {
  for (const char* name : {"parallel", "garage"}) {
    for (bool kanayama : {false, true}) {
      for (bool friction : {false, true}) {
        Scenario sc = test::builtin(name);
        if (kanayama) sc.velocity_controller.kind = VelocityControllerKind::kKanayama;
        sc.torque_controller.model_friction = friction;
        const ClosedLoop loop(sc);
        const State s = loop.initial_state();
        const ReferenceSample r = loop.reference().sample(1.0);
        VelocityCommand cmd;
        TorqueOutput out;
        State ds{};
        const long before = g_news;
        // one controller update: velocity law with its rate, torque law and estimator rates
        compute(loop.velocity_controller(), 1.0, {s[0], s[1], s[2]}, {s[3], s[4]}, r, cmd);
        loop.torque_controller().compute({s[3], s[4]}, cmd, Vec4(s[5], s[6], s[7], s[8]),
                                         Vec4(s[9], s[10], s[11], s[12]), out);
        // one right-hand side
        loop.rhs(s, ds, 1.0);
        EXPECT_EQ(g_news - before, 0) << name << " kanayama=" << kanayama;
        EXPECT_TRUE(std::isfinite(ds[3]));
      }
    }
  }
}

// nhtrack::Controller::update, both forms, with every option of the loop: exact hold and Euler,
// the regressor low-pass, saturation (frozen), quantisation, projection, wheel friction, q = 4,
// and a jittered period (the hold map recomputed)
TEST(NoAlloc, ControllerObjectUpdateAllocatesNothing) {
  for (const char* name : {"field_circle", "field_park"}) {
    for (EstimatorUpdate u : {EstimatorUpdate::kExactHold, EstimatorUpdate::kEuler})
    for (EstimatorType et : {EstimatorType::kGradient, EstimatorType::kComposite, EstimatorType::kLeastSquares}) {
      Scenario sc = test::builtin(name);
      sc.control.estimator_update = u;
      sc.torque_controller.estimator.type = et;  // composite, least_squares: the filters and P too
      sc.actuator_limits.wheel_torque_n_m = 0.8;
      sc.actuator.torque_resolution_n_m = 0.001;
      Controller ctl(sc);
      ControllerOutput out;
      const ReferenceSample r{1.0, 0.5, 0.2, 1.0, 0.1, 0.0, 0.0};
      ControllerMeasurement m{0.0, {0.9, 0.4, 0.1}, {0.8, 0.05}};
      ASSERT_EQ(ctl.update(m, out), Status::kOk);  // the first update (k = 0)
      const long before = g_news;
      for (int k = 1; k < 50; ++k) {
        m.t_s += 0.01 * (1.0 + 0.2 * std::sin(k));  // jitter: a new hold map at each period
        m.pose.x += 0.008;
        EXPECT_EQ(ctl.update(m, out), Status::kOk);
        EXPECT_EQ(ctl.update({m.t_s + 0.001, m.pose, m.velocity}, r, out), Status::kOk);
        m.t_s += 0.001;
      }
      EXPECT_EQ(g_news - before, 0) << name << " " << to_string(u) << " " << to_string(et);
      EXPECT_TRUE(std::isfinite(out.wheels.right_n_m));
    }
  }
}

// the parking options: polar law, hand-over (inside its blend), bandwidth gains, projection
TEST(NoAlloc, ParkingOptionsAllocateNothing) {
  struct Variant {
    const char* name;
    VelocityControllerKind kind;
    bool handover;
  };
  const Variant variants[] = {{"polar", VelocityControllerKind::kPolar, false},
                              {"paper+handover", VelocityControllerKind::kPaper, true},
                              {"kanayama+handover", VelocityControllerKind::kKanayama, true}};
  for (const Variant& v : variants) {
    for (double rho0 : {0.0, 0.01}) {
      Scenario sc = test::builtin("parallel");
      sc.velocity_controller.kind = v.kind;
      if (v.handover) {
        sc.velocity_controller.final_approach = FinalApproach::kPolar;
        sc.velocity_controller.handover = {0.0, 4.0};  // blending on [pi/(2c), pi/(2c) + 4]
      }
      sc.velocity_controller.polar.regularization_m = rho0;
      sc.torque_controller.bandwidth_rad_per_s = 3.0;
      sc.torque_controller.nominal_mass_kg = 10.0;
      sc.torque_controller.nominal_yaw_inertia_kg_m2 = 5.0;
      sc.torque_controller.projection = true;
      sc.torque_controller.projection_mass_kg = Vec2(0.0, 30.0);
      sc.torque_controller.projection_yaw_inertia_kg_m2 = Vec2(0.0, 15.0);
      ClosedLoop loop(sc);
      const double t = kPi / 0.2 + 1.0;  // inside the blend
      loop.set_piece(loop.reference().piece_at(t));
      State s = loop.initial_state();
      const ReferenceSample r = loop.reference().sample(t);
      s[0] = r.x + 0.004, s[1] = r.y - 0.003, s[3] = 0.1, s[4] = -0.05;  // within 2 rho0
      VelocityCommand cmd;
      TorqueOutput out;
      State ds{};
      Vec4 th(s[5], s[6], s[7], s[8]);
      const long before = g_news;
      compute(loop.velocity_controller(), t, {s[0], s[1], s[2]}, {s[3], s[4]}, r, cmd);
      loop.torque_controller().compute({s[3], s[4]}, cmd, th, Vec4(s[9], s[10], s[11], s[12]), out);
      loop.torque_controller().clamp_to_box(th);
      loop.rhs(s, ds, t);
      EXPECT_EQ(g_news - before, 0) << v.name << " rho0=" << rho0;
      EXPECT_TRUE(std::isfinite(ds[4]));
    }
  }
}

// the expression, samples (with a cusp) and waypoints references: a sample and a right-hand
// side, at an instant inside each piece (the stepped theta unwrapping past the expression's
// table included)
TEST(NoAlloc, CustomReferencesAllocateNothing) {
  const std::string data = std::string(NHTRACK_SOURCE_DIR) + "/tests/data/";
  std::vector<Scenario> scenarios = {test::builtin("figure_eight"), test::builtin("waypoints_loop"),
                                     load_scenario_file(data + "figure_eight_samples.yaml")};
  Scenario cusp = scenarios[2];
  cusp.reference.samples.file = data + "cusp_v.csv";  // build() fits it afresh
  cusp.duration_s = 2.0;  // the file's end: samples that end in motion cannot be held past it
  scenarios.push_back(cusp);
  // the expression: a run of 3650 s, so that its heading table covers it, and t = 3700 s is
  // sampled 50 s past the table's end (within the 60 s that sample() follows)
  scenarios[0].duration_s = 3650.0;
  for (const Scenario& sc : scenarios) {
    const ClosedLoop loop(sc);
    for (double t : {0.5, 1.5, 12.0, 3700.0}) {
      if (t > sc.duration_s && &sc != &scenarios[0]) continue;
      const std::size_t k = loop.reference().piece_at(t);
      ClosedLoop at = loop;
      at.set_piece(k);
      const State s = at.initial_state();
      State ds{};
      const long before = g_news;
      const ReferenceSample r = at.reference().sample(t, k);
      at.rhs(s, ds, t);
      EXPECT_EQ(g_news - before, 0) << sc.name << " t=" << t;
      EXPECT_TRUE(std::isfinite(r.theta) && std::isfinite(ds[0])) << sc.name << " t=" << t;
    }
  }
}

// The sensing layer at every control sample: Sensors::sample (encoders, odometry, a fix taken,
// one arriving late and replayed through the fused filter, read noise) and one fused-filter
// prediction and correction. Every sample of 2 s at 1 kHz is counted, so fixes taken, fixes
// arriving (0.0123 s late, replayed) and the samples between them are all covered.
TEST(NoAlloc, SensorsSampleAndFusedFilterUpdateAllocateNothing) {
  SensingSpec spec;
  spec.seed = 3;
  spec.pose = PoseSource::kFused;
  spec.velocity = VelocitySource::kEncoders;
  spec.encoders = {4096, 0.002};
  spec.odometry.wheel_radius_error = 0.002;
  spec.localization = {50.0, 0.001, 0.0035, 0.0123};
  spec.noise.position_sd_m = 0.0005;
  spec.noise.velocity_relative_sd = 0.01;
  const RobotParams robot = test::builtin("circle").robot;
  const double h = 1e-3, v = 1.0, w = 0.2;
  Sensors sensors(spec, robot, h);
  Measurement m;
  sensors.start({0.0, 0.0, 0.0}, {v, w}, {0.0, 0.0}, m);
  long worst = 0;
  for (long k = 1; k <= 2000; ++k) {
    const double t = static_cast<double>(k) * h;
    const double th = w * t;  // a closed-form arc
    const Pose q{v / w * std::sin(th), v / w * (1.0 - std::cos(th)), th};
    const double s = v * t, r = robot.wheel_radius_m, R = robot.half_track_m;
    const WheelAngles phi{(s + R * th) / r, (s - R * th) / r};
    const long before = g_news;
    sensors.sample(t, q, {v, w}, phi, m);
    worst = std::max(worst, g_news - before);
  }
  EXPECT_EQ(worst, 0);
  EXPECT_LT(std::hypot(m.pose.x - v / w * std::sin(0.4), m.pose.y - v / w * (1 - std::cos(0.4))), 0.01);
  // the filter alone: one prediction, one correction of a fix taken 5 predictions ago
  PoseFilter f;
  f.reset({0.0, 0.0, 0.0}, 16);
  f.set_geometry(0.1, 0.1, 0.25, 1e-4, 0.01);
  for (int i = 0; i < 10; ++i) f.predict(0.1, 0.09);
  const Mat3 rm = Vec3(1e-6, 1e-6, 1e-5).asDiagonal();
  const long before = g_news;
  f.predict(0.1, 0.09);
  const bool ok = f.correct(5, {0.05, 0.0, 0.0}, rm);
  EXPECT_EQ(g_news - before, 0);
  EXPECT_TRUE(ok);
}

// The robot's per-period estimators (control/odometry.hpp, pose_filter.hpp): Odometry::update
// from counts (through a 32-bit wrap), then PoseFilter::predict with its increments and a
// correction with a fix taken 5 periods ago, at every period of 1 s at 1 kHz; reset too.
TEST(NoAlloc, RobotOdometryAndFusedFilterAllocateNothing) {
  OdometryParams op;
  op.wheel_radius_right_m = 0.1;
  op.wheel_radius_left_m = 0.1;
  op.half_track_m = 0.25;
  op.counts_per_rev = 4096;
  Odometry odo(op);
  PoseFilter f;
  ASSERT_TRUE(f.set_geometry(0.1, 0.1, 0.25, 1e-4, 0.01));
  const Mat3 rm = Vec3(1e-6, 1e-6, 1e-5).asDiagonal();
  const std::int64_t start = 2147483647 - 20000;  // the counters wrap after ~0.3 s
  long before = g_news;
  odo.reset({}, start, start);
  ASSERT_TRUE(f.reset({}, 16));
  EXPECT_EQ(g_news - before, 0);
  long worst = 0, corrected = 0;
  OdometryStep st;
  for (std::int64_t k = 1; k <= 1000; ++k) {
    const auto reading = [](std::int64_t x) {
      return static_cast<std::int64_t>(static_cast<std::int32_t>(static_cast<std::uint32_t>(x)));
    };
    before = g_news;
    const Status s = odo.update(reading(start + 70 * k), reading(start + 60 * k), 1e-3, st);
    f.predict(st.dphi_right_rad, st.dphi_left_rad);
    if (k % 20 == 0) corrected += f.correct(5, st.pose, rm);
    worst = std::max(worst, g_news - before);
    ASSERT_EQ(s, Status::kOk);
  }
  EXPECT_EQ(worst, 0);
  EXPECT_EQ(corrected, 50);
  EXPECT_EQ(st.dcounts_right, 70);
}

// One period of the plant side of the sampled-data loop (SampledPlant::step: quantisation,
// latency, lag, Coulomb and viscous friction, sensing) on the ideal plant, in each of its three
// integrations.
TEST(NoAlloc, SampledPlantStepAllocatesNothing) {
  for (int mode = 0; mode < 3; ++mode) {
    Scenario sc = test::builtin("circle");
    sc.control.rate_hz = 1000.0;
    sc.control.latency_s = 0.0025;
    sc.actuator.torque_resolution_n_m = 0.001;
    if (mode >= 1) {
      sc.actuator.time_constant_s = 0.01;
      sc.sensing.pose = PoseSource::kFused;
      sc.sensing.encoders.counts_per_rev = 4096;
      sc.sensing.localization = {50.0, 0.001, 0.0035, 0.0123};
    }
    if (mode == 2) sc.actuator.coulomb_friction_n_m = 0.05;
    SampledPlant plant(sc);
    std::string err;
    long worst = 0;
    for (int k = 0; k < 200; ++k) {
      const long before = g_news;
      const Status st = plant.step({1.0, 0.8}, err);
      worst = std::max(worst, g_news - before);
      ASSERT_EQ(st, Status::kOk) << err;
    }
    EXPECT_EQ(worst, 0) << "mode " << mode;
    EXPECT_GT(plant.true_pose().x, 0.0);
  }
}
