// A reference given by two expressions, x_r(t) and y_r(t) [m] in t [s] (issue 9).
//
// The strings use + - * / ^ and parentheses, numbers, `pi`, the named parameters, and
// sin cos tan exp log sqrt atan atan2 sinh cosh tanh (log is natural; atan2(y, x)).
// Compilation (once, when the scenario is read):
//   1. muparser checks the syntax and the names, so that an error gives its column;
//   2. GiNaC parses the string and differentiates it symbolically three times;
//   3. the eight trees x, x', x'', x''', y, y', y'', y''' (' = d/dt) are compiled, with common
//      subexpressions shared, into one immutable straight-line program of double operations;
//   4. GiNaC's reading is cross-checked against muparser's value at a few times (they must
//      agree, so that e.g. 2^-1*t cannot silently mean 2^(-t));
//   5. theta_r is unwrapped from its value at t = 0 through a table (t_k, theta_k) with steps
//      that turn the heading by at most about 1 rad; the speed |p'| is checked on the way, and
//      so is the position against the velocity (Simpson's rule on p' over each step must give
//      p(t_k+1) - p(t_k) within 10%), which finds poles and jumps between samples: 1/(t-1.1)
//      and tan(t) are rejected with the time.
// Determinism: parameters and number literals are symbols to GiNaC (their values are kept
// aside), so GiNaC computes nothing in floating point, and the program lists the operands of
// sums and products in an order of canonical keys (hashes of printed leaves), not in GiNaC's
// address-dependent order: the program is the same in every process.
// Limits (docs/scenarios.md), checked before the work they bound: x and y at most 2000
// characters and 64 levels of nesting; each tree at most 20000 nodes before it is
// differentiated; the program at most kMaxRegisters - 2 operations; the table at most
// kMaxTableEntries entries.
// Evaluation runs the program on a stack array: no allocation, no shared mutable state, so
// one curve may be sampled from any number of threads at once.
//
// With p' = (x', y'), sigma = -1 when reversed (theta_r = tangent + pi, v_r < 0), else +1:
//   theta_r = angle(sigma p'),  v_r = sigma |p'|,  w_r = (p' x p'')/|p'|^2,
//   v_dot_r = sigma (p'.p'')/|p'|,
//   w_dot_r = (p' x p''')/|p'|^2 - 2 (p' x p'')(p'.p'')/|p'|^4,
// with a x b = a_x b_y - a_y b_x. Where |p'| < kMinSpeed the heading is undefined and compile()
// rejects the curve, naming the time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "nhtrack/reference/reference.hpp"

namespace nhtrack {

struct ExpressionSpec {
  std::string x;                                           // x_r(t) [m]
  std::string y;                                           // y_r(t) [m]
  std::vector<std::pair<std::string, double>> parameters;  // named constants, in order
  bool reverse = false;                                    // drive the path backwards

  bool operator==(const ExpressionSpec&) const = default;
};

class ExpressionCurve {
 public:
  static constexpr double kMinSpeed = 1e-9;  // m/s
  // theta_r table length for an unbounded curve [s] (or less, if kMaxTableEntries are reached
  // first); covering() extends it to a run's duration. Past the table, sample() unwraps by
  // stepping from the table's end, for at most kMaxPastTable_s.
  static constexpr double kDefaultHorizon = 60.0;
  static constexpr double kMaxPastTable_s = 60.0;
  // at most kMaxTableEntries entries, and at most kMaxTableWork program operations spent on
  // them (every evaluation counts, refused steps too): the table costs at most a few seconds
  // (3.4 s in Release for a chirp that needs more). The libFuzzer build (fuzz/build.sh defines
  // FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION, libFuzzer's convention) allows 100 times less
  // work: its instrumentation runs such an input 20 to 30 times slower, past the fuzzer's
  // timeout, and the same check still rejects it, only sooner.
  static constexpr std::size_t kMaxTableEntries = 10'000'000;
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  static constexpr double kMaxTableWork = 2e6;
#else
  static constexpr double kMaxTableWork = 2e8;
#endif
  static constexpr int kMaxRegisters = 4096;

  // Compiles and checks the curve on [0, horizon_s] (horizon_s = +inf: kDefaultHorizon).
  // Errors are InvalidInput with fields field + ".x", ".y", ".parameters.NAME" or field.
  static std::shared_ptr<const ExpressionCurve> compile(const ExpressionSpec& spec,
                                                        double horizon_s, const std::string& field);
  // The same curve with its table reaching horizon_s [s], checked on the way like compile();
  // nullptr if the table already reaches it. More than kMaxTableEntries entries throw
  // InvalidInput on duration_field.
  std::shared_ptr<const ExpressionCurve> covering(double horizon_s, const std::string& field,
                                                  const std::string& duration_field) const;

  // The reference at tau [s] (the piece's local time). Throws InvalidInput (field t_s) more
  // than kMaxPastTable_s past the table's end.
  ReferenceSample sample(double tau) const;
  // (x, x', x'', x''', y, y', y'', y''') at tau, in m, m/s, m/s^2, m/s^3.
  void derivatives(double tau, double out[8]) const;

  const ExpressionSpec& spec() const { return spec_; }
  double table_horizon_s() const { return table_t_.back(); }
  std::size_t num_operations() const { return code_.size(); }
  std::size_t table_size() const { return table_t_.size(); }

  // One operation of the program: register[i + 1] = op(register[a], register[b], c); register
  // 0 holds t.
  struct Instr {
    unsigned char op = 0;
    int a = 0, b = 0;
    double c = 0.0;
  };

 private:
  ExpressionCurve() = default;
  ReferenceSample kinematics(const double d[8], double theta_ref) const;
  // extends the table (from its last entry, or from t = 0) to horizon_s
  void build_table(double horizon_s, const std::string& field, const std::string& duration_field);

  ExpressionSpec spec_;
  std::vector<Instr> code_;
  int out_[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  double sigma_ = 1.0;
  std::vector<double> table_t_, table_theta_;  // unwrapped theta_r at t_k
  std::vector<std::uint32_t> bucket_;          // index into the table per kMaxStep of t
};

}  // namespace nhtrack
