// SPDX-License-Identifier: MIT
// Units. Inside the simulator everything is reduced (paper, Sec. III): length sigma (the disk radius),
// mass m (one disk), time tau = sigma / c with c = sqrt(V0/m). A case may speak cm and s instead;
// sigma_cm and sound_speed_cm_s convert. Model parameters (A, beta, mu) are always reduced, as in the paper.
#pragma once

#include <string>
#include <string_view>

namespace gb::core {

struct Units {
  enum class System { reduced, physical };

  // The paper's values (Sec. III): sigma = 0.8 cm, c = 3.0e5 cm/s.
  static constexpr double paper_sigma_cm = 0.8;
  static constexpr double paper_sound_speed_cm_s = 3.0e5;

  System system = System::reduced;
  double sigma_cm = paper_sigma_cm;
  double sound_speed_cm_s = paper_sound_speed_cm_s;

  double tau_s() const { return sigma_cm / sound_speed_cm_s; }

  // Case units -> reduced units (identity for System::reduced).
  double length(double value) const { return system == System::reduced ? value : value / sigma_cm; }
  double velocity(double value) const { return system == System::reduced ? value : value / sound_speed_cm_s; }
  double time(double value) const { return system == System::reduced ? value : value / tau_s(); }
  double angular_velocity(double value) const { return system == System::reduced ? value : value * tau_s(); }

  bool operator==(const Units&) const = default;
};

// Parses a velocity flag: a plain number is reduced, a number followed by "cm/s" is converted with `units`'
// sigma and c (the paper's by default). Throws InputError naming `what` on anything else.
double parse_velocity(std::string_view text, const Units& units, std::string_view what);

}  // namespace gb::core
