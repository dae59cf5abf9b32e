#include "nhtrack/reference/obstacle_planner.hpp"

#include <algorithm>
#include <ctime>
#include <cmath>
#include <list>
#include <mutex>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/datastructures/NearestNeighbors.h>
#include <ompl/util/Exception.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <sstream>

#include "nhtrack/core/error.hpp"
#include "nhtrack/reference/maneuver.hpp"
#include "nhtrack/model/polygon.hpp"
#include "rs_pieces.hpp"

namespace nhtrack {

namespace ob = ompl::base;
namespace og = ompl::geometric;

double polygon_width_m(const Polygon2& p) {
  const Polygon2 h = convex_hull(p);
  if (h.size() < 3) return 0.0;
  double w = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Point2 &a = h[i], &b = h[(i + 1) % h.size()];
    const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
    if (len == 0.0) continue;
    double far = 0.0;
    for (const Point2& q : h)
      far = std::max(far, std::abs((b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0])) / len);
    w = std::min(w, far);
  }
  return w;
}

namespace {

using Pose3 = std::array<double, 3>;

// The geometry every check needs: footprint, obstacles with their boxes, clearance.
struct World {
  Polygon2 footprint;
  std::vector<Polygon2> obstacles;
  std::vector<std::array<double, 4>> boxes;  // xmin, ymin, xmax, ymax
  double clearance_m = 0.0;
  double reach_m = 0.0;  // r_F: the farthest footprint vertex from the axle

  World(const PlanningSpace& s, double c) : footprint(s.footprint), obstacles(s.obstacles), clearance_m(c) {
    for (const Point2& p : footprint) reach_m = std::max(reach_m, std::hypot(p[0], p[1]));
    for (const Polygon2& o : obstacles) {
      std::array<double, 4> b{o[0][0], o[0][1], o[0][0], o[0][1]};
      for (const Point2& p : o)
        b = {std::min(b[0], p[0]), std::min(b[1], p[1]), std::max(b[2], p[0]), std::max(b[3], p[1])};
      boxes.push_back(b);
    }
  }

  // the first obstacle closer than the clearance to F(q), or -1; `slack` gets a lower bound
  // of min_i dist(F(q), O_i) - c (valid when no obstacle is hit)
  int first_hit(const Pose3& q, double* slack = nullptr) const {
    const double r = reach_m + clearance_m;
    double lo = std::numeric_limits<double>::infinity();
    Polygon2 f;
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const auto& b = boxes[i];
      const double dx = std::max({b[0] - q[0], 0.0, q[0] - b[2]});
      const double dy = std::max({b[1] - q[1], 0.0, q[1] - b[3]});
      const double box_d = std::hypot(dx, dy);
      if (box_d > r) {  // the box is out of reach: its distance bounds the footprint's
        lo = std::min(lo, box_d - reach_m - clearance_m);
        continue;
      }
      if (f.empty()) f = place(footprint, Pose{q[0], q[1], q[2]});
      if (clearance_m > 0.0 || slack) {
        const double d = polygon_distance(f, obstacles[i]);
        if (clearance_m > 0.0 ? d < clearance_m : (d == 0.0 && polygons_intersect(f, obstacles[i])))
          return static_cast<int>(i);
        lo = std::min(lo, d - clearance_m);
      } else if (polygons_intersect(f, obstacles[i])) {
        return static_cast<int>(i);
      }
    }
    if (slack) *slack = lo;
    return -1;
  }
};

Pose3 pose_of(const ob::State* s) {
  const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
  return {se2->getX(), se2->getY(), se2->getYaw()};
}

// Walks the pieces from q, checking the footprint at poses along them; false at the first
// pose that hits an obstacle. The step after a pose is max(slack, delta) / (1 + r_F / rho) of
// path length (slack: its distance to the obstacles beyond the clearance): no footprint point
// moves by more than that, so a step within the slack cannot reach an obstacle, and the
// spacing is never above the resolution delta / (1 + r_F / rho) where the slack is smaller.
// The end pose is always checked; *hit names the obstacle.
bool walk_clear(const World& w, const std::vector<ManeuverPiece>& pieces, double rho, Pose3 q,
                double delta_m, int* hit = nullptr) {
  const double k = 1.0 + w.reach_m / rho;
  double slack = 0.0;
  for (const ManeuverPiece& p : pieces) {
    const double len = std::abs(p.signed_length_m), sigma = p.signed_length_m < 0 ? -1.0 : 1.0;
    Pose3 e = q;
    double s = 0.0;
    while (s < len) {
      s = std::min(len, s + std::max(slack, delta_m) / k);
      advance_pose(p.kind, rho, q[0], q[1], q[2], sigma * s, e[0], e[1], e[2]);
      const int i = w.first_hit(e, &slack);
      if (i >= 0) {
        if (hit) *hit = i;
        return false;
      }
    }
    q = e;
  }
  return true;
}

// The footprint's validity at a state.
class Validity : public ob::StateValidityChecker {
 public:
  Validity(const ob::SpaceInformationPtr& si, const World& w) : ob::StateValidityChecker(si), w_(w) {}
  bool isValid(const ob::State* s) const override { return w_.first_hit(pose_of(s)) < 0; }

 private:
  const World& w_;
};

// A motion is the Reeds-Shepp (Dubins) path between its states, checked at poses along it (walk_clear) of
// path length (OMPL's DiscreteMotionValidator counts steps per component of SE(2), which
// undersamples a path with a cusp between two near states).
class PathValidator : public ob::MotionValidator {
 public:
  PathValidator(const ob::SpaceInformationPtr& si, const World& w, ManeuverPlanner planner,
                double rho, double delta_m)
      : ob::MotionValidator(si), w_(w), planner_(planner), rho_(rho), delta_m_(delta_m) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const auto pieces = rs_pieces(*si_->getStateSpace(), planner_, rho_, s1, s2);
    const bool ok = walk_clear(w_, pieces, rho_, pose_of(s1), delta_m_);
    if (ok) ++valid_;
    else ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(s1, s2)) return true;
    // the start only: conservative (RRT* does not use this form)
    if (last_valid.first) si_->copyState(last_valid.first, s1);
    last_valid.second = 0.0;
    return false;
  }

 private:
  const World& w_;
  ManeuverPlanner planner_;
  double rho_, delta_m_;
};

// Uniform samples in the bounds with a generator seeded for each plan.
class SeededSampler : public ob::StateSampler {
 public:
  explicit SeededSampler(const ob::StateSpace* space) : ob::StateSampler(space) {
    rng_.setLocalSeed(kObstaclePlanSeed);
  }
  void sampleUniform(ob::State* s) override {
    const auto& b = space_->as<ob::SE2StateSpace>()->getBounds();
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    const double x = rng_.uniformReal(b.low[0], b.high[0]);
    const double y = rng_.uniformReal(b.low[1], b.high[1]);
    se2->setXY(x, y);
    se2->setYaw(rng_.uniformReal(-M_PI, M_PI));
  }
  void sampleUniformNear(ob::State* s, const ob::State* near, double d) override {
    const Pose3 q = pose_of(near);
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    const double x = rng_.uniformReal(q[0] - d, q[0] + d);
    const double y = rng_.uniformReal(q[1] - d, q[1] + d);
    se2->setXY(x, y);
    se2->setYaw(std::remainder(q[2] + rng_.uniformReal(-d, d), 2.0 * M_PI));
    space_->enforceBounds(s);
  }
  void sampleGaussian(ob::State* s, const ob::State* mean, double sd) override {
    const Pose3 q = pose_of(mean);
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    const double x = rng_.gaussian(q[0], sd);
    const double y = rng_.gaussian(q[1], sd);
    se2->setXY(x, y);
    se2->setYaw(std::remainder(rng_.gaussian(q[2], sd), 2.0 * M_PI));
    space_->enforceBounds(s);
  }
};

// RRT* (or Informed RRT*) whose own generator is reseeded before it plans.
template <class P>
class ReseededPlanner : public P {
 public:
  using P::P;
  void reseed() { this->rng_.setLocalSeed(kObstaclePlanSeed); }
};

std::string describe(const Pose3& p) {
  return "[" + format_number(p[0]) + ", " + format_number(p[1]) + ", " + format_number(p[2]) + "]";
}

// the obstacle nearest to the segment from a to b (for the message when nothing else names one)
int nearest_to_segment(const World& w, const Pose3& a, const Pose3& b) {
  const Polygon2 seg{{a[0], a[1]}, {b[0], b[1]}, {b[0] + 1e-9, b[1] + 1e-9}};
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    const double d = polygon_distance(seg, w.obstacles[i]);
    if (d < best_d) best_d = d, best = static_cast<int>(i);
  }
  return best;
}

// Exact nearest neighbours under the Reeds-Shepp (Dubins) path length d, which is never below
// the Euclidean distance e between the positions: candidates are taken in order of e, and d is
// computed only while e can still beat the k-th best d (or is within the radius). The same
// answers as a linear scan, in a deterministic order (d, then insertion), at a fraction of the
// path-length evaluations (OMPL's linear and approximate structures evaluate d for every
// element, about 1 ms per query at 1000 states; this was 94 % of planning time).
template <typename T>
class PathLengthNeighbors : public ompl::NearestNeighbors<T> {
 public:
  void clear() override { data_.clear(); }
  bool reportsSortedResults() const override { return true; }
  void add(const T& d) override { data_.push_back(d); }
  void add(const std::vector<T>& d) override { data_.insert(data_.end(), d.begin(), d.end()); }
  bool remove(const T& d) override {
    for (std::size_t i = data_.size(); i-- > 0;)
      if (data_[i] == d) {
        data_.erase(data_.begin() + static_cast<std::ptrdiff_t>(i));
        return true;
      }
    return false;
  }
  T nearest(const T& d) const override {
    std::vector<T> one;
    nearestK(d, 1, one);
    if (one.empty()) throw ompl::Exception("no elements in the nearest-neighbour structure");
    return one[0];
  }
  void nearestK(const T& q, std::size_t k, std::vector<T>& out) const override {
    out.clear();
    if (k == 0) return;
    order(q);
    std::vector<std::pair<double, std::size_t>> best;  // (d, index), sorted, at most k
    for (const auto& [e, i] : lower_) {
      if (best.size() == k && e > best.back().first) break;
      const std::pair<double, std::size_t> c{this->distFun_(data_[i], q), i};
      if (best.size() == k && !(c < best.back())) continue;
      best.insert(std::upper_bound(best.begin(), best.end(), c), c);
      if (best.size() > k) best.pop_back();
    }
    for (const auto& b : best) out.push_back(data_[b.second]);
  }
  void nearestR(const T& q, double r, std::vector<T>& out) const override {
    out.clear();
    order(q);
    std::vector<std::pair<double, std::size_t>> in;
    for (const auto& [e, i] : lower_) {
      if (e > r) break;
      const double d = this->distFun_(data_[i], q);
      if (d <= r) in.emplace_back(d, i);
    }
    std::sort(in.begin(), in.end());
    for (const auto& b : in) out.push_back(data_[b.second]);
  }
  std::size_t size() const override { return data_.size(); }
  void list(std::vector<T>& d) const override { d = data_; }

 private:
  static const ob::SE2StateSpace::StateType* se2(const T& t) {
    return t->state->template as<ob::SE2StateSpace::StateType>();
  }
  // lower_: (e, index) for every element, ascending
  void order(const T& q) const {
    const auto* a = se2(q);
    lower_.resize(data_.size());
    for (std::size_t i = 0; i < data_.size(); ++i) {
      const auto* b = se2(data_[i]);
      lower_[i] = {std::hypot(a->getX() - b->getX(), a->getY() - b->getY()), i};
    }
    std::sort(lower_.begin(), lower_.end());
  }
  std::vector<T> data_;
  mutable std::vector<std::pair<double, std::size_t>> lower_;
};

// CPU time of the calling thread [s]: the budget does not depend on the machine's load or on
// the other threads of a sweep (a wall-clock budget could turn a plan into an error under load)
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Planned {
  std::vector<ManeuverPiece> pieces;
  ObstaclePlanStats stats;
};

Planned plan_uncached(const ManeuverSpec& spec, const Pose3& start, const PlanningSpace& space,
                      const std::string& field) {
  const double t_begin = thread_cpu_s();
  const double rho = spec.turning_radius_m, c = spec.min_clearance_m;
  const World w(space, c);
  // the start and goal footprints must be clear
  for (const auto& [pose, what] : {std::pair{start, "start"}, std::pair{spec.goal, "goal"}})
    if (const int i = w.first_hit(pose); i >= 0)
      throw InvalidInput("obstacles[" + std::to_string(i) + "]", std::to_string(w.obstacles[i].size()) + " points",
                         std::string("overlaps the ") + what + " footprint at " + describe(pose) +
                             (c > 0 ? " or comes closer to it than reference.min_clearance_m = " +
                                          format_number(c) + " m"
                                    : ""));
  // motion resolution (see the header)
  double w_min = std::numeric_limits<double>::infinity();
  for (const Polygon2& o : w.obstacles) w_min = std::min(w_min, polygon_width_m(o));
  const double delta_m = std::min(0.01, 0.5 * w_min);

  std::shared_ptr<ob::SE2StateSpace> sp;
  if (spec.planner == ManeuverPlanner::kReedsShepp) sp = std::make_shared<ob::ReedsSheppStateSpace>(rho);
  else sp = std::make_shared<ob::DubinsStateSpace>(rho);
  ob::ScopedState<ob::SE2StateSpace> s0(sp), s1(sp);
  s0->setXY(start[0], start[1]);
  s0->setYaw(start[2]);
  s1->setXY(spec.goal[0], spec.goal[1]);
  s1->setYaw(spec.goal[2]);

  // the exact shortest path, when it is clear, is the optimum: no sampling
  {
    Planned direct;
    direct.pieces = rs_pieces(*sp, spec.planner, rho, s0.get(), s1.get());
    if (walk_clear(w, direct.pieces, rho, start, delta_m)) {
      for (const ManeuverPiece& p : direct.pieces) direct.stats.length_m += std::abs(p.signed_length_m);
      direct.stats.planner_length_m = direct.stats.length_m;
      direct.stats.seconds = (thread_cpu_s() - t_begin);
      return direct;
    }
  }

  // bounds: start, goal and obstacle vertices, grown by 2 rho + r_F + c
  double lo_x = std::min(start[0], spec.goal[0]), hi_x = std::max(start[0], spec.goal[0]);
  double lo_y = std::min(start[1], spec.goal[1]), hi_y = std::max(start[1], spec.goal[1]);
  for (const auto& b : w.boxes)
    lo_x = std::min(lo_x, b[0]), lo_y = std::min(lo_y, b[1]), hi_x = std::max(hi_x, b[2]), hi_y = std::max(hi_y, b[3]);
  const double margin = 2.0 * rho + w.reach_m + c;
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, lo_x - margin);
  bounds.setHigh(0, hi_x + margin);
  bounds.setLow(1, lo_y - margin);
  bounds.setHigh(1, hi_y + margin);
  sp->setBounds(bounds);
  sp->setStateSamplerAllocator([](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s); });

  auto si = std::make_shared<ob::SpaceInformation>(sp);
  si->setStateValidityChecker(std::make_shared<Validity>(si, w));
  si->setMotionValidator(std::make_shared<PathValidator>(si, w, spec.planner, rho, delta_m));
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  // Reeds-Shepp: the tree grows from the goal (a slot is the narrow end; a tree rooted there
  // grows out of it, where one from the start must hit it by a lucky connection), and the path
  // is driven the other way (measured once while it was built, not regenerated: on park_slot's
  // 20 drawn starts all 20 planned in about 1 s each; from the start, 6 found no path in 4000
  // iterations and the rest took 16-23 s).
  const bool from_goal = spec.planner == ManeuverPlanner::kReedsShepp;
  if (from_goal) pdef->setStartAndGoalStates(s1, s0, 1e-9);
  else pdef->setStartAndGoalStates(s0, s1, 1e-9);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));

  std::shared_ptr<og::RRTstar> planner;
  if (spec.obstacle_planner == ObstaclePlanner::kRrtStar) {
    auto p = std::make_shared<ReseededPlanner<og::RRTstar>>(si);
    p->reseed();
    planner = p;
  } else {
    auto p = std::make_shared<ReseededPlanner<og::InformedRRTstar>>(si);
    p->reseed();
    planner = p;
  }
  planner->setNearestNeighbors<PathLengthNeighbors>();
  planner->setProblemDefinition(pdef);
  planner->setup();

  // stop on iterations (deterministic); the CPU-time budget is only a cap
  unsigned first = 0;
  bool timed_out = false;
  const ob::PlannerTerminationCondition ptc([&] {
    const unsigned it = planner->numIterations();
    if (first == 0 && std::isfinite(planner->bestCost().value())) first = it;
    if ((thread_cpu_s() - t_begin) >
        spec.plan_time_budget_s)
      timed_out = true;
    return timed_out || it >= kMaxIterations || (first > 0 && it >= first + kRefineIterations);
  });
  planner->solve(ptc);
  if (timed_out)
    throw InvalidInput(field + ".plan_time_budget_s", format_number(spec.plan_time_budget_s),
                       "planning around the obstacles took longer (stopped after " +
                           std::to_string(planner->numIterations()) + " of at most " +
                           std::to_string(kMaxIterations) + " iterations); raise the budget");
  if (!pdef->hasExactSolution()) {
    // name the first obstacle the obstacle-free path meets, else the nearest to the segment
    ob::ScopedState<ob::SE2StateSpace> a(sp), b(sp);
    a = s0, b = s1;
    int hit = -1;
    walk_clear(w, rs_pieces(*sp, spec.planner, rho, a.get(), b.get()), rho, start, delta_m, &hit);
    if (hit < 0) hit = nearest_to_segment(w, start, spec.goal);
    throw InvalidInput(field + ".goal", describe(spec.goal),
                       "no collision-free path found in " + std::to_string(kMaxIterations) +
                           " planner iterations; obstacles[" + std::to_string(hit) +
                           "] blocks the way (the direct path meets it, or it is the nearest)");
  }
  auto& path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  Planned out;
  out.stats.iterations = planner->numIterations();
  out.stats.first_solution_iteration = first;
  out.stats.planner_length_m = path.length();
  // shortcut: from each kept state, the farthest later state it reaches with a valid path
  const auto& st = path.getStates();
  std::vector<std::size_t> keep{0};
  while (keep.back() + 1 < st.size()) {
    std::size_t j = st.size() - 1;
    while (j > keep.back() + 1 && !si->checkMotion(st[keep.back()], st[j])) --j;
    keep.push_back(j);
  }
  // the last state is the goal exactly (the tolerance is 1e-9)
  for (std::size_t k = 0; k + 1 < keep.size(); ++k)
    for (const ManeuverPiece& p : rs_pieces(*sp, spec.planner, rho, st[keep[k]], st[keep[k + 1]]))
      out.pieces.push_back(p);
  if (from_goal) {  // the same path driven the other way: pieces reversed, each length negated
    std::reverse(out.pieces.begin(), out.pieces.end());
    for (ManeuverPiece& p : out.pieces) p.signed_length_m = -p.signed_length_m;
  }
  for (const ManeuverPiece& p : out.pieces) out.stats.length_m += std::abs(p.signed_length_m);
  out.stats.seconds = (thread_cpu_s() - t_begin);
  return out;
}

// the memo key: every input that shapes the path, exactly (hex floats)
std::string key_of(const ManeuverSpec& spec, const Pose3& start, const PlanningSpace& space) {
  std::ostringstream k;
  k << std::hexfloat << static_cast<int>(spec.planner) << ' ' << static_cast<int>(spec.obstacle_planner)
    << ' ' << spec.turning_radius_m << ' ' << spec.min_clearance_m << ' ' << spec.plan_time_budget_s;
  for (double v : start) k << ' ' << v;
  for (double v : spec.goal) k << ' ' << v;
  k << " F";
  for (const Point2& p : space.footprint) k << ' ' << p[0] << ' ' << p[1];
  for (const Polygon2& o : space.obstacles) {
    k << " O";
    for (const Point2& p : o) k << ' ' << p[0] << ' ' << p[1];
  }
  return k.str();
}

// the last few plans (a run builds its reference several times; sweeps repeat scenarios)
std::mutex memo_mutex;
std::list<std::pair<std::string, Planned>> memo;

}  // namespace

void clear_obstacle_plan_memo() {
  const std::lock_guard<std::mutex> lock(memo_mutex);
  memo.clear();
}

std::vector<ManeuverPiece> plan_around_obstacles(const ManeuverSpec& spec,
                                                 const std::array<double, 3>& start,
                                                 const PlanningSpace& space,
                                                 const std::string& field,
                                                 ObstaclePlanStats* stats) {
  // one seed per process, before the first generator exists; OMPL's log stays quiet
  static std::once_flag once;
  std::call_once(once, [] {
    ompl::msg::noOutputHandler();
    ompl::RNG::setSeed(kObstaclePlanSeed);
  });
  constexpr std::size_t kMemo = 16;
  const std::string key = key_of(spec, start, space);
  {
    const std::lock_guard<std::mutex> lock(memo_mutex);
    for (auto it = memo.begin(); it != memo.end(); ++it)
      if (it->first == key) {
        memo.splice(memo.begin(), memo, it);
        if (stats) *stats = it->second.stats;
        return it->second.pieces;
      }
  }
  Planned p = plan_uncached(spec, start, space, field);
  if (stats) *stats = p.stats;
  const std::lock_guard<std::mutex> lock(memo_mutex);
  memo.emplace_front(key, p);
  if (memo.size() > kMemo) memo.pop_back();
  return p.pieces;
}

}  // namespace nhtrack
