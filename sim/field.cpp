// SPDX-License-Identifier: MIT
#include "sim/field.hpp"

namespace gb::sim {

Field Field::from_case(const core::FieldSpec& spec, const core::BoxSpec& box) {
  Field f;
  if (!spec.enabled) return f;
  f.on = true;
  f.ax = spec.g * spec.tilt_x;
  f.ay = spec.g * spec.tilt_y;
  f.diagonal = std::hypot(box.width, box.height);
  // Without ramps the plate is the whole box: a_ramp = 0 and no disk inside the box is beyond its edges.
  f.x_lo = 0.0;
  f.x_hi = box.width;
  f.y_lo = 0.0;
  f.y_hi = box.height;
  if (spec.ramps.enabled) {
    f.a_ramp = spec.g * std::sin(spec.ramps.angle_deg * M_PI / 180.0);
    f.ramp_width_x = 0.5 * (box.width - spec.ramps.plate_width);
    f.ramp_width_y = 0.5 * (box.height - spec.ramps.plate_height);
    f.x_lo = f.ramp_width_x;
    f.x_hi = box.width - f.ramp_width_x;
    f.y_lo = f.ramp_width_y;
    f.y_hi = box.height - f.ramp_width_y;
  }
  return f;
}

}  // namespace gb::sim
