// SPDX-License-Identifier: MIT
// A running simulation: state, box, contact law, neighbour list, clock.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include "core/case.hpp"
#include "sim/adaptive_step.hpp"
#include "sim/contact/force_loop.hpp"
#include "sim/contact/law_list.hpp"
#include "sim/field.hpp"
#include "sim/integrate/gear5.hpp"
#include "sim/integrate/symplectic_euler.hpp"
#include "sim/integrate/velocity_verlet.hpp"
#include "sim/neighbor/neighbor_list.hpp"
#include "sim/neighbor/skin.hpp"
#include "sim/state.hpp"

namespace gb::sim {

struct Observables {
  double E_T = 0.0;         // translational kinetic energy, m sigma^2/tau^2
  double E_R = 0.0;         // rotational kinetic energy
  double momentum_x = 0.0;  // total momentum, m sigma/tau
  double momentum_y = 0.0;
  double angular_momentum = 0.0;  // about the centre of mass, spin included, m sigma^2/tau
  double contacts = 0.0;          // number of touching pairs
  double max_overlap = 0.0;       // largest overlap, sigma
  double E_P = 0.0;               // potential energy in the external field (sim/field.hpp), m sigma^2/tau^2

  static constexpr std::array<std::string_view, 8> names = {
      "E_T", "E_R", "momentum_x", "momentum_y", "angular_momentum", "contacts", "max_overlap", "E_P"};
  static constexpr std::array<std::string_view, 8> units = {
      "m sigma^2/tau^2", "m sigma^2/tau^2", "m sigma/tau", "m sigma/tau", "m sigma^2/tau", "1",
      "sigma",           "m sigma^2/tau^2"};
  // The observables of a run without a field: E_P (last) is written only when the case has a [field], so
  // that the outputs of the other runs are unchanged.
  static constexpr std::size_t count_without_field = 7;
  std::array<double, 8> values() const {
    return {E_T, E_R, momentum_x, momentum_y, angular_momentum, contacts, max_overlap, E_P};
  }
};

Observables observe(const State& s, const NeighborList& list, const Field& field = Field{});

class Simulation {
 public:
  // Builds the neighbour list and evaluates the initial forces. skin: the neighbour list's skin (sigma), or
  // std::nullopt for the skin chosen from the scene (choose_skin, sim/neighbor/skin.hpp: from the initial
  // state, dt and the fastest disk's speed, chosen again when a field is set). With adaptive steps an auto
  // skin becomes core::default_skin at the first adaptive_dt(): the free-flight step is bounded by
  // skin/(4 v_max) there, which the rule of choose_skin does not weigh.
  Simulation(State state, Box box, contact::AnyLawParams law, double dt,
             std::optional<double> skin = core::default_skin);

  void advance(std::int64_t steps);

  const State& state() const { return state_; }
  const Box& box() const { return box_; }
  const NeighborList& neighbors() const { return list_; }
  double skin() const { return list_.skin(); }
  bool auto_skin() const { return auto_skin_; }  // the skin is choose_skin's (until adaptive_dt() ran)
  // The last choice of the rule (meaningful while auto_skin()): the skin, listed pairs per disk, steps
  // between rebuilds and the modelled cost.
  const SkinChoice& skin_choice() const { return skin_choice_; }
  const contact::AnyLawParams& law() const { return law_; }
  double dt() const { return dt_; }
  // step * dt for fixed steps; the sum of the steps taken once advance_to() has run.
  double time() const { return variable_ ? time_ : static_cast<double>(step_) * dt_; }
  std::int64_t step() const { return step_; }
  Observables observe() const { return sim::observe(state_, list_, field_); }

  // The external field (default off), added to the contact forces at every force evaluation; setting it
  // recomputes the forces.
  void set_field(const Field& field);
  const Field& field() const { return field_; }

  // The integrator (default velocity Verlet, advance()'s fused OpenMP loop). The others step one disk pass at a
  // time on one thread (set_threads is ignored by them): symplectic Euler (integrate/symplectic_euler.hpp) and
  // the Gear predictor-corrector (integrate/gear5.hpp, which starts its derivatives from the current forces).
  void set_integrator(core::Integrator integrator);
  core::Integrator integrator() const { return integrator_; }

  // run.onset (sim/contact/onset.hpp): with exact, the force of a pair's first step of contact is corrected so
  // that the steps' impulses integrate its singular rise; none (default) is the plain force, bit for bit. Not
  // with gear5 (GB_ASSERT; the case parser refuses it).
  void set_onset(core::Onset onset);
  core::Onset onset() const { return onset_; }

  // Steps of the adaptive rule (sim/adaptive_step.hpp) until time() == t_stop exactly (the last step is cut
  // to land on it, and the one before halved when the remainder would be a sliver), on one thread, with the
  // integrator set; or until max_steps steps were taken. Returns the number of steps taken; dt() is then the
  // last step the rule gave.
  std::int64_t advance_to(double t_stop, const AdaptiveRule& rule,
                          std::int64_t max_steps = std::numeric_limits<std::int64_t>::max());

  // The step the adaptive rule gives now (rebuilds the neighbour list first when a disk moved more than
  // skin/4 since its build).
  double adaptive_dt(const AdaptiveRule& rule);

  // Recomputes the forces from the current state (after the state was changed from outside).
  void refresh_forces();

  // OpenMP threads of advance() (default 1). Disks are split into `threads` equal index ranges; pair forces
  // on a disk of another range are buffered and added after a barrier in thread order, so a run is
  // bit-identical run to run for a given thread count; across thread counts the force sums differ by
  // summation order only.
  void set_threads(int threads);
  int threads() const { return threads_; }

  // With cell order on (default off), the disks are renumbered in cell order at every neighbour-list rebuild
  // (and now), so that neighbours are close in memory. state().id[k] is then the input id of disk k; anything
  // indexed by disk must go through it (run.cpp writes frames in id order).
  void set_cell_order(bool on);
  bool cell_order() const { return cell_order_; }

  // Continues from a checkpoint (sim/checkpoint.hpp): the state in this simulation's disk order, the step
  // count, and the neighbour list's reference positions (the positions of its last build, in the same order).
  // The list is rebuilt from those positions, which gives the very list the checkpointed run held (a build is
  // a function of the positions alone), so the run continues bit for bit. The forces and predicted velocities
  // come with the state; nothing is recomputed.
  void restore(State state, std::int64_t step, const std::vector<double>& reference_x,
               const std::vector<double>& reference_y);

  // Heap bytes held: state, neighbour list, scratch (the memory per disk of docs/performance.md).
  std::size_t bytes() const;

 private:
  void rebuild();            // neighbour list (and cell order); sizes the foreign-force buffers
  void choose_skin_now();    // with an auto skin: choose_skin from the state, dt and field, and rebuild
  void step_once(double h);  // one step of the integrator, one thread (not the fused Verlet loop)
  void reserve_foreign();    // capacity for every pair whose partner lies in another thread's range

  State state_;
  Box box_;
  contact::AnyLawParams law_;
  double dt_;
  Field field_;
  NeighborList list_;
  bool auto_skin_ = false;
  SkinChoice skin_choice_;
  std::int64_t step_ = 0;
  core::Integrator integrator_ = core::Integrator::verlet;
  core::Onset onset_ = core::Onset::none;
  GearHistory gear_;
  bool variable_ = false;  // advance_to() has run: time_ is the clock
  double time_ = 0.0;      // tau
  int threads_ = 1;
  bool cell_order_ = false;
  std::vector<double> scratch_;                              // for State::permute
  std::vector<std::vector<contact::ForeignForce>> foreign_;  // per thread
  std::vector<std::size_t> bounds_;   // thread t owns disks [bounds_[t], bounds_[t + 1])
  std::vector<unsigned char> moved_;  // per thread, padded to a cache line
};

// dt = t_c / steps_per_contact with t_c the elastic Hertz contact time of two of the smallest disks at the
// largest possible approach speed (twice the fastest disk's speed v_max), capped at friction_fraction times the friction branch's stability
// bound for the lightest pair. With a field on, v_max is the field's bound on the speed a disk can reach,
// v_max^2 = max_i v_i^2 + 2 field.largest_drop() (energy conservation for one disk falling through the
// largest potential drop in the box; collisions may share energy unevenly, but t_c ~ v^{-1/5} makes dt
// insensitive to that). Throws InputError when every disk is at rest and no field sets a speed.
double auto_time_step(const contact::AnyLawParams& law, const State& s, double steps_per_contact,
                      double friction_fraction, const Field& field = Field{});

// The fastest speed a disk can reach, v_max above: the fastest disk's, raised by the field's largest drop.
double largest_speed(const State& s, const Field& field);

}  // namespace gb::sim
