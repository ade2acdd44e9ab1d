// SPDX-License-Identifier: MIT
#include "sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include <omp.h>

#include "core/error.hpp"
#include "sim/contact/force_loop.hpp"

namespace gb::sim {

Observables observe(const State& s, const NeighborList& list, const Field& field) {
  Observables o;
  double m_total = 0.0, cx = 0.0, cy = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    m_total += s.mass[i];
    cx += s.mass[i] * s.x[i];
    cy += s.mass[i] * s.y[i];
  }
  if (m_total > 0.0) {
    cx /= m_total;
    cy /= m_total;
  }
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double m = s.mass[i];
    o.E_T += 0.5 * m * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
    o.E_R += 0.5 * s.inertia[i] * s.omega[i] * s.omega[i];
    o.momentum_x += m * s.vx[i];
    o.momentum_y += m * s.vy[i];
    o.angular_momentum += m * ((s.x[i] - cx) * s.vy[i] - (s.y[i] - cy) * s.vx[i]) + s.inertia[i] * s.omega[i];
  }
  const auto stats = contact::contact_stats(s, list);
  o.contacts = static_cast<double>(stats.contacts);
  o.max_overlap = stats.max_overlap;
  o.E_P = field_energy(s, field);
  return o;
}

Simulation::Simulation(State state, Box box, contact::AnyLawParams law, double dt, std::optional<double> skin)
    : state_(std::move(state)),
      box_(box),
      law_(law),
      dt_(dt),
      list_(skin.value_or(core::default_skin)),
      auto_skin_(!skin) {
  GB_ASSERT(dt_ > 0.0 && std::isfinite(dt_), "time step {}", dt_);
  GB_ASSERT(!skin || (*skin >= 0.0 && std::isfinite(*skin)), "skin = {}", skin.value_or(0.0));
  set_threads(1);
  if (auto_skin_) {
    choose_skin_now();
  } else {
    rebuild();
  }
  refresh_forces();
}

void Simulation::choose_skin_now() {
  if (!auto_skin_) return;
  // The fastest speed a disk is expected to reach: auto_time_step's bound (a field's largest drop included).
  skin_choice_ = choose_skin(state_, dt_, largest_speed(state_, field_), core::default_skin);
  list_.set_skin(skin_choice_.skin);
  rebuild();
}

void Simulation::set_threads(int threads) {
  GB_ASSERT(threads >= 1, "threads = {}", threads);
  threads_ = threads;
  const std::size_t n = state_.size();
  const auto t_count = static_cast<std::size_t>(threads);
  bounds_.resize(t_count + 1);
  for (std::size_t t = 0; t <= t_count; ++t)
    bounds_[t] = n * t / t_count;
  foreign_.assign(t_count, {});
  moved_.assign(64 * t_count, 0);
  if (list_.start().size() == n + 1) reserve_foreign();
}

void Simulation::reserve_foreign() {
  if (threads_ < 2) return;
  for (std::size_t t = 0; t + 1 < bounds_.size(); ++t) {
    foreign_[t].reserve(contact::count_foreign_pairs(list_, bounds_[t], bounds_[t + 1]));
  }
}

void Simulation::set_cell_order(bool on) {
  cell_order_ = on;
  if (on) rebuild();
}

void Simulation::rebuild() {
  if (cell_order_) {
    list_.bin(state_);
    state_.permute(list_.cell_order(), scratch_);
    if (!gear_.a[0].empty()) {  // the Gear derivatives go with their disks
      const auto& order = list_.cell_order();
      for (auto* arr : gear_.arrays()) {
        scratch_.resize(arr->size());
        for (std::size_t k = 0; k < arr->size(); ++k)
          scratch_[k] = (*arr)[order[k]];
        arr->swap(scratch_);
      }
    }
  }
  list_.build(state_);
  reserve_foreign();
}

std::size_t Simulation::bytes() const {
  std::size_t b = state_.bytes() + list_.bytes() + gear_.bytes() + scratch_.capacity() * sizeof(double) +
                  moved_.capacity() + bounds_.capacity() * sizeof(std::size_t);
  for (const auto& f : foreign_)
    b += f.capacity() * sizeof(contact::ForeignForce);
  return b;
}

void Simulation::restore(State state, std::int64_t step, const std::vector<double>& reference_x,
                         const std::vector<double>& reference_y) {
  GB_ASSERT(state.size() == state_.size() && reference_x.size() == state.size() &&
                reference_y.size() == state.size(),
            "restore: {} disks, {} reference positions, for a simulation of {}", state.size(),
            reference_x.size(), state_.size());
  state_ = std::move(state);
  step_ = step;
  State at_build = state_;
  at_build.x = reference_x;
  at_build.y = reference_y;
  list_.build(at_build);
  reserve_foreign();
}

void Simulation::refresh_forces() {
  state_.pvx = state_.vx;
  state_.pvy = state_.vy;
  state_.pomega = state_.omega;
  if (list_.needs_rebuild(state_)) rebuild();
  contact::visit_law(law_, [&]<class Law>(const typename Law::Params& p) {
    contact::accumulate_forces<Law>(p, state_, list_);
  });
  if (field_.on) add_field_forces(state_, field_, 0, state_.size());
  if (integrator_ == core::Integrator::gear5) gear_.start(state_);
}

void Simulation::set_integrator(core::Integrator integrator) {
  integrator_ = integrator;
  if (integrator_ == core::Integrator::gear5) {
    gear_.start(state_);
  } else {
    gear_ = GearHistory{};
  }
}

void Simulation::set_onset(core::Onset onset) {
  GB_ASSERT(onset == core::Onset::none || integrator_ != core::Integrator::gear5,
            "run.onset = exact with the gear5 integrator");
  onset_ = onset;
}

void Simulation::step_once(double h) {
  const std::size_t n = state_.size();
  bool moved = false;
  switch (integrator_) {
    case core::Integrator::verlet:
      moved = kick_drift_predict(state_, h, box_, 0, n, list_.reference_x(), list_.reference_y(),
                                 list_.rebuild_limit2(), true);
      break;
    case core::Integrator::symplectic_euler:
      moved = symplectic_euler_pass(state_, h, box_, 0, n, list_.reference_x(), list_.reference_y(),
                                    list_.rebuild_limit2());
      break;
    case core::Integrator::gear5:
      moved = gear5_predict(state_, gear_, h, box_, 0, n, list_.reference_x(), list_.reference_y(),
                            list_.rebuild_limit2());
      break;
  }
  if (moved) {
    try {
      rebuild();
    } catch (const NumericalError& e) {
      throw NumericalError(fmt::format("step {} (t = {:.6g} tau): {}", step_ + 1, time() + h, e.what()));
    }
  }
  const double onset_h = onset_ == core::Onset::exact ? h : 0.0;
  contact::visit_law(law_, [&]<class Law>(const typename Law::Params& p) {
    contact::accumulate_forces<Law>(p, state_, list_, 0, n, nullptr, true, onset_h);
  });
  if (field_.on) add_field_forces(state_, field_, 0, n);
  if (integrator_ == core::Integrator::verlet) final_kick(state_, h, 0, n);
  if (integrator_ == core::Integrator::gear5) gear5_correct(state_, gear_, h, 0, n);
}

double Simulation::adaptive_dt(const AdaptiveRule& rule) {
  if (auto_skin_) {  // adaptive steps keep the default skin (the constructor's comment)
    auto_skin_ = false;
    if (list_.skin() != core::default_skin) {
      list_.set_skin(core::default_skin);
      rebuild();
    }
  }
  auto e = disk_extremes(state_, list_, box_);
  if (e.d_max > 0.25 * list_.skin()) {
    rebuild();
    e = disk_extremes(state_, list_, box_);
  }
  return contact::visit_law(law_, [&]<class Law>(const typename Law::Params& p) {
    return adaptive_time_step<Law>(p, state_, list_, e, rule);
  });
}

std::int64_t Simulation::advance_to(double t_stop, const AdaptiveRule& rule, std::int64_t max_steps) {
  if (!variable_) {
    time_ = time();
    variable_ = true;
  }
  std::int64_t taken = 0;
  while (time_ < t_stop && taken < max_steps) {
    double h = adaptive_dt(rule);
    GB_ASSERT(h > 0.0, "adaptive step {} at t = {}", h, time_);
    const double left = t_stop - time_;
    const bool last = h >= left;
    if (last) {
      h = left;
    } else {
      dt_ = h;
      if (h > 0.5 * left) h = 0.5 * left;  // no sliver of a last step
    }
    step_once(h);
    ++step_;
    ++taken;
    time_ = last ? t_stop : time_ + h;
  }
  return taken;
}

void Simulation::set_field(const Field& field) {
  field_ = field;
  choose_skin_now();
  refresh_forces();
}

// One parallel region for all the steps. Per step, thread t on its disks [lo, hi):
//   (final kick of the previous step +) kick, drift, predict, displacement check, zero the forces -> barrier
//   all threads: rebuild if any disk moved > skin/2 (one thread; the others wait)
//   forces of the pairs (i in [lo, hi), j); shares of j outside [lo, hi) into its buffer -> barrier
//   the buffered shares aimed at [lo, hi), from the buffers of threads 0, 1, ... in order
// and after the last step the final kick. The buffers are read after the force barrier and cleared by their
// owner after the next step's first barrier, so no two threads touch one array element between barriers.
void Simulation::advance(std::int64_t steps) {
  if (steps <= 0) return;
  if (integrator_ != core::Integrator::verlet) {  // one thread, a pass per step
    for (std::int64_t k = 0; k < steps; ++k) {
      step_once(dt_);
      ++step_;
      if (variable_) time_ += dt_;
    }
    return;
  }
  GB_ASSERT(bounds_.back() == state_.size(), "state size changed to {} (was {})", state_.size(),
            bounds_.back());
  // A rebuild that throws (a non-finite position, NeighborList::bin) must not leave the parallel region as an
  // exception: it is caught, every thread stops after the same step, and it is rethrown here with the step.
  std::exception_ptr failure;
  std::int64_t done = steps;
  const double onset_h = onset_ == core::Onset::exact ? dt_ : 0.0;
  contact::visit_law(law_, [&]<class Law>(const typename Law::Params& p) {
    const int n_threads = threads_;
#pragma omp parallel num_threads(n_threads) if (n_threads > 1)
    {
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      const std::size_t lo = bounds_[t], hi = bounds_[t + 1];
      auto* foreign = n_threads > 1 ? &foreign_[t] : nullptr;
      for (std::int64_t k = 0; k < steps; ++k) {
        const bool moved = k == 0
                               ? kick_drift_predict(state_, dt_, box_, lo, hi, list_.reference_x(),
                                                    list_.reference_y(), list_.rebuild_limit2(), true)
                               : kick_kick_drift_predict(state_, dt_, box_, lo, hi, list_.reference_x(),
                                                         list_.reference_y(), list_.rebuild_limit2(), true);
        moved_[64 * t] = moved ? 1 : 0;
        if (n_threads > 1) {
#pragma omp barrier
        }
        bool any = false;
        for (int u = 0; u < n_threads; ++u)
          any = any || moved_[64 * static_cast<std::size_t>(u)] != 0;
        if (any) {
#pragma omp single
          {
            try {
              rebuild();
            } catch (const NumericalError& e) {
              done = k;
              failure = std::make_exception_ptr(
                  NumericalError(fmt::format("step {} (t = {:.6g} tau): {}", step_ + k + 1,
                                             static_cast<double>(step_ + k + 1) * dt_, e.what())));
            } catch (...) {
              done = k;
              failure = std::current_exception();
            }
          }  // the single's barrier: every thread sees `failure`
          if (failure) break;
        }
        if (foreign != nullptr) foreign->clear();
        contact::accumulate_forces<Law>(p, state_, list_, lo, hi, foreign, true, onset_h);
        if (field_.on) add_field_forces(state_, field_, lo, hi);  // [lo, hi) is this thread's own
        if (n_threads > 1) {
#pragma omp barrier
          for (const auto& f : foreign_)
            contact::apply_foreign(state_, f, lo, hi);
        }
      }
      if (!failure) final_kick(state_, dt_, lo, hi);
    }
  });
  step_ += done;
  if (variable_) time_ += static_cast<double>(done) * dt_;
  if (failure) std::rethrow_exception(failure);
}

double largest_speed(const State& s, const Field& field) {
  double v_max = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i)
    v_max = std::max(v_max, std::hypot(s.vx[i], s.vy[i]));
  return field.on ? std::sqrt(v_max * v_max + 2.0 * field.largest_drop()) : v_max;
}

double auto_time_step(const contact::AnyLawParams& law, const State& s, double steps_per_contact,
                      double friction_fraction, const Field& field) {
  const double v_max = largest_speed(s, field);
  double m_min = std::numeric_limits<double>::infinity(), r_min = m_min;
  for (std::size_t i = 0; i < s.size(); ++i) {
    m_min = std::min(m_min, s.mass[i]);
    r_min = std::min(r_min, s.radius[i]);
  }
  if (!(v_max > 0.0)) {
    throw InputError(
        "run.dt = \"auto\": every disk is at rest (and no field accelerates them), so no impact speed sets "
        "the contact time; give dt");
  }
  return contact::visit_law(law, [&]<class Law>(const typename Law::Params& p) {
    // The shortest contact: two of the smallest, lightest disks (m_eff = m/2, R* = R/2).
    const double t_c = Law::contact_time(p, 0.5 * m_min, 0.5 * r_min, 2.0 * v_max);
    // Tangential mass of two equal disks of mass m: 1/m_t = 2/m + 2 R^2/I = 6/m.
    const double dt_friction = friction_fraction * Law::max_stable_dt(p, m_min / 6.0);
    return std::min(t_c / steps_per_contact, dt_friction);
  });
}

}  // namespace gb::sim
