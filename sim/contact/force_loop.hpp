// SPDX-License-Identifier: MIT
// The pair-force loop, a template over the contact law (STYLE G1): instantiated once per law, no virtual
// call.
//
// Geometry of a pair (i, j):
//   normal, tangent     n = (r_i - r_j)/r,  t = z x n = (-n_y, n_x)
//   overlap             xi = R_i + R_j - r,  d(xi)/dt = -(v_i - v_j).n
//   effective radius    R* = R_i R_j / (R_i + R_j)                       (the law's Hertz stiffness)
//   lever arms          a_i = r R_i/(R_i + R_j),  a_j = r R_j/(R_i + R_j)
//   contact velocity    v_t = (v_i - v_j).t - (omega_i a_i + omega_j a_j)
//   force on i          F = f_n n + f_t t  (on j: -F)
//   torques             tau_i = -a_i f_t,  tau_j = -a_j f_t
// a_i + a_j = r: the tangential force then exerts no net torque on the pair, and angular momentum is conserved
// exactly (to round-off). The law sees the predicted velocities pvx, pvy, pomega (integrate/velocity_verlet.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "sim/contact/geometry.hpp"
#include "sim/contact/onset.hpp"
#include "sim/neighbor/neighbor_list.hpp"
#include "sim/state.hpp"

namespace gb::sim::contact {

struct ContactStats {
  std::size_t contacts = 0;
  double max_overlap = 0.0;
};

// A pair force on a disk outside the calling thread's range [lo, hi): applied after all threads are done
// (Simulation::advance), in a fixed order, so that the sums are the same run to run.
struct ForeignForce {
  std::uint32_t j;
  double fx, fy, torque;
};

namespace detail {

inline constexpr std::size_t batch_size = 64;

// Inputs (gathered) and outputs (computed) of up to batch_size touching pairs, on the stack.
struct PairBatch {
  alignas(64) double dx[batch_size], dy[batch_size], r2[batch_size], rsum[batch_size], ri[batch_size];
  alignas(64) double dvx[batch_size], dvy[batch_size], wi[batch_size], wj[batch_size];
  alignas(64) double fx[batch_size], fy[batch_size], ti[batch_size], tj[batch_size];
  alignas(64) double hvx[batch_size],
      hvy[batch_size];  // run.onset = "exact" only: the drift velocities' v_i - v_j
  std::uint32_t i[batch_size], j[batch_size];
};

struct Sums {  // disk i's own force and torque, summed over its pairs before they are added to fx[i]
  std::size_t i;
  double fx, fy, tq;
};

// The arithmetic of m touching pairs, on contiguous arrays: vectorised (no branches, no aliasing).
template <class Law>
inline void compute_batch(const typename Law::Params& params, std::size_t m, PairBatch& b) noexcept {
  // hot loop: no allocation, no virtual calls
  const typename Law::Params p = params;  // a local copy: no aliasing with the outputs
  const double* __restrict dx = b.dx;
  const double* __restrict dy = b.dy;
  const double* __restrict r2 = b.r2;
  const double* __restrict rsum = b.rsum;
  const double* __restrict ri = b.ri;
  const double* __restrict bdvx = b.dvx;
  const double* __restrict bdvy = b.dvy;
  const double* __restrict wi = b.wi;
  const double* __restrict wj = b.wj;
  double* __restrict ofx = b.fx;
  double* __restrict ofy = b.fy;
  double* __restrict oti = b.ti;
  double* __restrict otj = b.tj;
  for (std::size_t c = 0; c < m; ++c) {
    const double r = std::sqrt(r2[c]);
    const double inv_r = 1.0 / r;
    const double nx = dx[c] * inv_r, ny = dy[c] * inv_r;
    const double q = ri[c] / rsum[c];  // R_i/(R_i + R_j): the lever arm's share and R* = R_j q
    const double a_i = r * q, a_j = r - a_i;
    const double dvx = bdvx[c], dvy = bdvy[c];
    const Geometry g{rsum[c] - r, -(dvx * nx + dvy * ny), -dvx * ny + dvy * nx - (wi[c] * a_i + wj[c] * a_j),
                     (rsum[c] - ri[c]) * q};
    const Force f = Law::evaluate(p, g);
    ofx[c] = f.f_n * nx - f.f_t * ny;
    ofy[c] = f.f_n * ny + f.f_t * nx;
    oti[c] = a_i * f.f_t;
    otj[c] = a_j * f.f_t;
  }
}

// run.onset = "exact" (contact/onset.hpp): the pairs of the batch whose contact opened within the last step h
// get Law::evaluate_onset's force instead of Law::evaluate's. Such a pair touches now, approaches, and did not
// touch at the step's start, whose separation is d - h (v_i - v_j) with v the step's drift velocity (State::vx,
// vy when the forces are computed: v_{n+1/2} of velocity Verlet, v_{n+1} of symplectic Euler; gathered into
// hvx, hvy). theta, the fraction of the step spent in contact, interpolates the overlap linearly between the
// two. The test runs on the whole batch without branches (vectorised); the square roots and the law only for
// the new contacts, which are few.
template <class Law>
inline void correct_onsets(const typename Law::Params& p, std::size_t m, PairBatch& b, double h) noexcept {
  alignas(64) unsigned char is_new[batch_size];
  unsigned any = 0;
  for (std::size_t c = 0; c < m; ++c) {
    const double px = b.dx[c] - h * b.hvx[c], py = b.dy[c] - h * b.hvy[c];
    const bool approaching = b.dvx[c] * b.dx[c] + b.dvy[c] * b.dy[c] < 0.0;
    const bool apart_before = px * px + py * py >= b.rsum[c] * b.rsum[c];
    is_new[c] = static_cast<unsigned char>(approaching & apart_before);
    any |= is_new[c];
  }
  if (any == 0) return;
  for (std::size_t c = 0; c < m; ++c) {
    if (is_new[c] == 0) continue;
    const double px = b.dx[c] - h * b.hvx[c], py = b.dy[c] - h * b.hvy[c];
    const double r = std::sqrt(b.r2[c]);
    const double inv_r = 1.0 / r;
    const double xi = b.rsum[c] - r, xi_prev = b.rsum[c] - std::sqrt(px * px + py * py);  // xi_prev <= 0 < xi
    const double theta = xi / (xi - xi_prev);
    const double nx = b.dx[c] * inv_r, ny = b.dy[c] * inv_r;
    const double q = b.ri[c] / b.rsum[c];
    const double a_i = r * q, a_j = r - a_i;
    const double dvx = b.dvx[c], dvy = b.dvy[c];
    const Geometry g{xi, -(dvx * nx + dvy * ny), -dvx * ny + dvy * nx - (b.wi[c] * a_i + b.wj[c] * a_j),
                     (b.rsum[c] - b.ri[c]) * q};
    const Force f = Law::evaluate_onset(p, g, theta, h);
    b.fx[c] = f.f_n * nx - f.f_t * ny;
    b.fy[c] = f.f_n * ny + f.f_t * nx;
    b.ti[c] = a_i * f.f_t;
    b.tj[c] = a_j * f.f_t;
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define GB_FORCE_LOOP_AVX2 1
// The same arithmetic compiled for AVX2 (4 pairs per instruction; no FMA, so the results are bit-identical to
// compute_batch), chosen at run time on CPUs that have it.
template <class Law>
[[gnu::target("avx2")]] void compute_batch_avx2(const typename Law::Params& params, std::size_t m,
                                                PairBatch& b) noexcept {
  compute_batch<Law>(params, m, b);
}
inline bool cpu_has_avx2() noexcept {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
#endif

template <class Law>
inline void compute_batch_best(const typename Law::Params& params, std::size_t m, PairBatch& b,
                               [[maybe_unused]] bool avx2) noexcept {
#ifdef GB_FORCE_LOOP_AVX2
  if (avx2) {
    compute_batch_avx2<Law>(params, m, b);
    return;
  }
#endif
  compute_batch<Law>(params, m, b);
}

// The batch's forces, in list order: i's own sums are carried in `sums` and added to fx[i] when the batch
// moves on to the next disk; j's share goes to fx[j] (lo <= j < hi) or to `foreign`.
inline void scatter_batch(std::size_t m, const PairBatch& b, double* __restrict fx, double* __restrict fy,
                          double* __restrict tq, std::size_t lo, std::size_t hi,
                          std::vector<ForeignForce>* foreign, Sums& sums) noexcept {
  // hot loop: no allocation, no virtual calls
  std::size_t cur = sums.i;
  double fxi = sums.fx, fyi = sums.fy, tqi = sums.tq;
  const std::size_t span = hi - lo;
  for (std::size_t c = 0; c < m; ++c) {
    if (b.i[c] != cur) {
      fx[cur] += fxi;
      fy[cur] += fyi;
      tq[cur] += tqi;
      fxi = fyi = tqi = 0.0;
      cur = b.i[c];
    }
    fxi += b.fx[c];
    fyi += b.fy[c];
    tqi -= b.ti[c];
    const std::size_t j = b.j[c];
    if (j - lo < span) {  // unsigned: lo <= j < hi
      fx[j] -= b.fx[c];
      fy[j] -= b.fy[c];
      tq[j] -= b.tj[c];
    } else {
      foreign->push_back({static_cast<std::uint32_t>(j), b.fx[c], b.fy[c], b.tj[c]});
    }
  }
  sums = {cur, fxi, fyi, tqi};
}

}  // namespace detail

// Forces on the disks i in [lo, hi) from their pairs in the half list, and on their partners j. fx, fy,
// torque of [lo, hi) are zeroed first (unless `zeroed`: the caller did it in its own pass). A partner j
// inside [lo, hi) gets its share directly; one outside gets it through `foreign` (nullptr: the range is all
// disks, no partner can be outside). `foreign` must have the capacity for every such pair
// (count_foreign_pairs): push_back then never allocates.
//
// Three passes over batches of up to 64 touching pairs, so that the middle one (all the arithmetic: two
// square roots and two divisions per pair, the law) runs on contiguous arrays and is vectorised:
//   gather   for each pair of the list: the distance test; a touching pair's inputs into the batch
//   compute  per pair of the batch: geometry, Law::evaluate, force and torques            (SIMD, no branches)
//   scatter  in list order: the sums on i (local, added to fx[i] after its last pair) and on j
// Every pair sees the same floating-point operations as in the plain loop (IEEE sqrt and division are exact
// in SIMD too), and the sums are taken in the same order: the result does not depend on the batching.
// onset_h > 0 (run.onset = "exact"): the step h just taken; the pairs whose contact opened within it get the
// onset's corrected force (detail::correct_onsets) between compute and scatter. 0: no correction, and the
// loop is today's instruction for instruction (a separate instantiation).
namespace detail {
template <class Law, bool Onset>
void accumulate_forces(const typename Law::Params& p, State& s, const NeighborList& list, std::size_t lo,
                       std::size_t hi, std::vector<ForeignForce>* foreign, bool zeroed,
                       double onset_h) noexcept {
  // hot loop: no allocation, no virtual calls
  if (!zeroed) {
    std::fill(s.fx.begin() + static_cast<std::ptrdiff_t>(lo), s.fx.begin() + static_cast<std::ptrdiff_t>(hi),
              0.0);
    std::fill(s.fy.begin() + static_cast<std::ptrdiff_t>(lo), s.fy.begin() + static_cast<std::ptrdiff_t>(hi),
              0.0);
    std::fill(s.torque.begin() + static_cast<std::ptrdiff_t>(lo),
              s.torque.begin() + static_cast<std::ptrdiff_t>(hi), 0.0);
  }
  const auto* __restrict start = list.start().data();
  const auto* __restrict nbr = list.neighbors().data();
  double* __restrict fx = s.fx.data();
  double* __restrict fy = s.fy.data();
  double* __restrict tq = s.torque.data();
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict vx = s.pvx.data();
  const double* __restrict vy = s.pvy.data();
  const double* __restrict w = s.pomega.data();
  const double* __restrict rad = s.radius.data();
  const double* __restrict hvx = s.vx.data();
  const double* __restrict hvy = s.vy.data();
#ifdef GB_FORCE_LOOP_AVX2
  const bool avx2 = detail::cpu_has_avx2();
#else
  const bool avx2 = false;
#endif
  detail::PairBatch b;
  detail::Sums sums{lo, 0.0, 0.0, 0.0};  // the disk whose own sums are being taken, and the sums
  std::size_t m = 0;
  for (std::size_t i = lo; i < hi; ++i) {  // gather
    const double xi = x[i], yi = y[i], ri = rad[i], vxi = vx[i], vyi = vy[i], wi = w[i];
    for (auto k = start[i]; k < start[i + 1]; ++k) {
      const std::size_t j = nbr[k];
      const double dx = xi - x[j];
      const double dy = yi - y[j];
      const double r2 = dx * dx + dy * dy;
      const double rsum = ri + rad[j];
      if (r2 >= rsum * rsum) continue;
      b.dx[m] = dx;
      b.dy[m] = dy;
      b.r2[m] = r2;
      b.rsum[m] = rsum;
      b.ri[m] = ri;
      b.dvx[m] = vxi - vx[j];
      b.dvy[m] = vyi - vy[j];
      b.wi[m] = wi;
      b.wj[m] = w[j];
      b.i[m] = static_cast<std::uint32_t>(i);
      b.j[m] = static_cast<std::uint32_t>(j);
      if constexpr (Onset) {
        b.hvx[m] = hvx[i] - hvx[j];
        b.hvy[m] = hvy[i] - hvy[j];
      }
      if (++m == detail::batch_size) {
        detail::compute_batch_best<Law>(p, m, b, avx2);
        if constexpr (Onset) detail::correct_onsets<Law>(p, m, b, onset_h);
        detail::scatter_batch(m, b, fx, fy, tq, lo, hi, foreign, sums);
        m = 0;
      }
    }
  }
  detail::compute_batch_best<Law>(p, m, b, avx2);
  if constexpr (Onset) detail::correct_onsets<Law>(p, m, b, onset_h);
  detail::scatter_batch(m, b, fx, fy, tq, lo, hi, foreign, sums);
  if (hi > lo) {
    fx[sums.i] += sums.fx;
    fy[sums.i] += sums.fy;
    tq[sums.i] += sums.tq;
  }
}
}  // namespace detail

// onset_h > 0 selects the instantiation with the onset's correction; 0 the plain one (today's code).
template <class Law>
void accumulate_forces(const typename Law::Params& p, State& s, const NeighborList& list, std::size_t lo,
                       std::size_t hi, std::vector<ForeignForce>* foreign, bool zeroed = false,
                       double onset_h = 0.0) noexcept {
  if (onset_h > 0.0) {
    detail::accumulate_forces<Law, true>(p, s, list, lo, hi, foreign, zeroed, onset_h);
  } else {
    detail::accumulate_forces<Law, false>(p, s, list, lo, hi, foreign, zeroed, 0.0);
  }
}

// All disks, one thread.
template <class Law>
void accumulate_forces(const typename Law::Params& p, State& s, const NeighborList& list) noexcept {
  accumulate_forces<Law>(p, s, list, 0, s.size(), nullptr);
}

// Adds the foreign forces aimed at [lo, hi), in buffer order.
inline void apply_foreign(State& s, const std::vector<ForeignForce>& foreign, std::size_t lo,
                          std::size_t hi) noexcept {
  // hot loop: no allocation, no virtual calls
  for (const auto& e : foreign) {
    if (e.j - lo < hi - lo) {
      s.fx[e.j] -= e.fx;
      s.fy[e.j] -= e.fy;
      s.torque[e.j] -= e.torque;
    }
  }
}

// Pairs (i, j) of the half list with i in [lo, hi) and j outside.
inline std::size_t count_foreign_pairs(const NeighborList& list, std::size_t lo, std::size_t hi) {
  std::size_t count = 0;
  for (std::size_t i = lo; i < hi; ++i) {
    for (auto k = list.start()[i]; k < list.start()[i + 1]; ++k)
      count += (list.neighbors()[k] - lo >= hi - lo);
  }
  return count;
}

// Number of touching pairs and the largest overlap, from the current positions.
inline ContactStats contact_stats(const State& s, const NeighborList& list) {
  ContactStats st;
  const auto& start = list.start();
  const auto& nbr = list.neighbors();
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (auto k = start[i]; k < start[i + 1]; ++k) {
      const std::size_t j = nbr[k];
      const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
      const double overlap = s.radius[i] + s.radius[j] - std::sqrt(dx * dx + dy * dy);
      if (overlap > 0.0) {
        ++st.contacts;
        st.max_overlap = std::max(st.max_overlap, overlap);
      }
    }
  }
  return st;
}

}  // namespace gb::sim::contact
