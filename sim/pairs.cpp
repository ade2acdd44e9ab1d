// SPDX-License-Identifier: MIT
#include "sim/pairs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <string>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "sim/collide.hpp"

namespace gb::sim {

double uniform01(std::mt19937_64& g) {
  // The top 53 bits of one 64-bit output: every double k 2^-53, k = 0 .. 2^53 - 1, equally likely.
  return static_cast<double>(g() >> 11) * 0x1.0p-53;
}

std::vector<PairDraw> draw_pairs(const core::PairsSpec& pairs) {
  std::mt19937_64 g(pairs.seed);
  std::vector<PairDraw> out(static_cast<std::size_t>(std::max(pairs.count, 0)));
  for (auto& d : out) {
    const double u1 = uniform01(g);
    const double u2 = uniform01(g);
    d.speed = pairs.speed_lo + (pairs.speed_hi - pairs.speed_lo) * u1;
    d.impact = pairs.impact_lo + (pairs.impact_hi - pairs.impact_lo) * u2;
  }
  return out;
}

CollisionSetup pair_setup(const core::Case& c, const contact::AnyLawParams& law, double speed,
                          double impact) {
  CollisionSetup s;
  s.v = speed;
  s.b = 2.0 * impact;
  s.law = law;
  s.dt = c.run.dt;
  s.steps_per_contact = c.run.steps_per_contact;
  s.friction_fraction = c.run.friction_dt_fraction;
  s.integrator = c.run.integrator;
  s.onset = c.run.onset;
  return s;
}

std::vector<PairCollision> collide_pairs(const core::Case& c) {
  if (!c.is_pairs()) {
    throw InputError(fmt::format("{}: not a [pairs] case: run_pairs needs a [pairs] table", c.file.string()));
  }
  const auto law = contact::make_law(c.model);
  const auto run_one = [&](double speed, double impact) {
    return collide(pair_setup(c, law, speed, impact));
  };
  std::vector<PairCollision> out;
  for (const auto& d : draw_pairs(c.pairs))
    out.push_back({false, d, run_one(d.speed, d.impact)});
  for (const double speed : {c.pairs.speed_lo, 0.5 * (c.pairs.speed_lo + c.pairs.speed_hi), c.pairs.speed_hi})
    out.push_back({true, PairDraw{speed, 0.0}, run_one(speed, 0.0)});
  return out;
}

PairsReport run_pairs(const core::Case& c, const std::filesystem::path& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  const auto collisions = collide_pairs(c);
  std::string text = fmt::format("# granbench {}: case {}; reduced units\n", gb::version, c.name);
  text +=
      "kind,speed,impact,energy_ratio,eps_n,eps_t,px_before,py_before,px_after,py_after,L_before,L_after\n";
  PairsReport report;
  for (const auto& p : collisions) {
    const auto& r = p.result;
    text += fmt::format(
        "{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
        p.head_on ? "head_on" : "random", p.draw.speed, p.draw.impact, r.energy_ratio, r.eps_n, r.eps_t,
        r.px_before, r.py_before, r.px_after, r.py_after, r.L_before, r.L_after);
    ++(p.head_on ? report.head_on : report.random);
  }
  report.file = out_dir / "pairs.csv";
  std::filesystem::create_directories(out_dir);
  core::write_text_atomically(report.file, text);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace gb::sim
