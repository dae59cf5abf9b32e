// The reference at the output-grid times, shared by the runs that follow the same reference
// on the same grid (issue 32): a sweep's runs, or simulate() called again on a scenario.
//
// At every output-grid point t_i strictly inside an integrator step the simulator evaluates
// the controller on the interpolated state (simulator.cpp, grid_inside). The part of that
// evaluation that depends on t_i alone is the reference sample r(t_i) of the piece in use and
// sin t_i, cos t_i (SharedTrig::sin_t, cos_t, of the velocity law and the disturbance): for
// `parallel` one sincos, an atan, a square root and the dual-number divisions of the
// reference, and the sincos of t, about a third of an observation. They are the same numbers
// in every run with the same pieces (corridor_path.hpp's same_pieces: kinds, durations and
// parameters bit for bit, shared data by identity) and the same grid, so the first such run
// records them and the later ones read them: bit for bit what they would compute, since each
// entry is used only when its time and piece are the run's, bit for bit (else it is computed).
//
// A table holds one GridTime per grid point (112 B), at most kMaxPoints of them (5.6 MB); at
// most kMemo tables are kept, until the process ends. Thread-safe (a mutex around the memo; a
// table is immutable once published, at the end of the run that recorded it).
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "corridor_path.hpp"
#include "nhtrack/sim/closed_loop.hpp"

namespace nhtrack::detail {

class GridReference {
 public:
  static constexpr long kMaxPoints = 50'001;

  // the table of (ref, output_dt_s, n_grid) if a run published one; else this run records
  GridReference(const Reference& ref, double output_dt_s, long n_grid)
      : ref_(ref), dt_(output_dt_s), n_(n_grid) {
    if (n_grid > kMaxPoints) return;
    {
      const std::lock_guard<std::mutex> lock(mu());
      for (const Entry& e : memo())
        if (e.n == n_ && same_bits(e.dt, dt_) && same_pieces(e.pieces, ref_.pieces())) {
          table_ = e.table;
          return;
        }
    }
    recording_ = true;
    rec_.reserve(static_cast<std::size_t>(n_grid));
  }

  // the recorded time values of grid point i at time t of piece `piece`, or nullptr
  const TimeValues* find(long i, double t, std::size_t piece) const {
    if (!table_ || i >= static_cast<long>(table_->size())) return nullptr;
    const GridTime& g = (*table_)[static_cast<std::size_t>(i)];
    return same_bits(g.t, t) && g.piece == piece ? &g.values : nullptr;
  }

  // records grid point i (the points come in order, each once): o was computed at time t
  // with the formula of piece `piece`
  void record(long i, double t, std::size_t piece, const Observation& o) {
    if (!recording_ || !pad(i)) return;
    rec_.push_back({t, piece, {o.ref, o.trig.sin_t, o.trig.cos_t}});
  }

  // publishes the recording (the grid points it does not have, those at a step end or after
  // a failure, are left to be computed)
  void publish() {
    if (!recording_ || !pad(n_)) return;
    recording_ = false;
    auto table = std::make_shared<const std::vector<GridTime>>(std::move(rec_));
    const std::lock_guard<std::mutex> lock(mu());
    std::vector<Entry>& m = memo();
    for (const Entry& e : m)
      if (e.n == n_ && same_bits(e.dt, dt_) && same_pieces(e.pieces, ref_.pieces())) return;
    m.insert(m.begin(), Entry{std::vector<Piece>(ref_.pieces().begin(), ref_.pieces().end()), dt_, n_,
                              std::move(table)});
    if (m.size() > kMemo) m.pop_back();
  }

 private:
  static constexpr std::size_t kMemo = 4;
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);  // no piece: not recorded
  struct GridTime {
    double t;
    std::size_t piece;
    TimeValues values;
  };
  // entries up to i (exclusive) not recorded; false if i is already past
  bool pad(long i) {
    if (i < static_cast<long>(rec_.size())) return false;
    while (static_cast<long>(rec_.size()) < i) rec_.push_back({0.0, kNone, {}});
    return true;
  }
  struct Entry {
    std::vector<Piece> pieces;  // a copy: the shared data it names stays alive
    double dt;
    long n;
    std::shared_ptr<const std::vector<GridTime>> table;
  };
  static std::mutex& mu() {
    static std::mutex m;
    return m;
  }
  static std::vector<Entry>& memo() {  // most recent first
    static std::vector<Entry> m;
    return m;
  }

  const Reference& ref_;
  double dt_;
  long n_;
  std::shared_ptr<const std::vector<GridTime>> table_;
  bool recording_ = false;
  std::vector<GridTime> rec_;
};

}  // namespace nhtrack::detail
