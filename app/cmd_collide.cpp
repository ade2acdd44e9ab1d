// SPDX-License-Identifier: MIT
// granbench collide --v V [--b B] [--A A --beta BETA --mu MU] [--dt DT] [--onset none|exact] [--phase F] [--json]:
// one binary collision. The law's options (--A, --beta, --mu) and their defaults are its own parameter table's.
#include <fmt/core.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "core/case.hpp"
#include "core/error.hpp"
#include "core/units.hpp"
#include "sim/collide.hpp"

namespace gb::app {

namespace {
nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
}  // namespace

void add_collide_command(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("collide", "One binary collision: restitution, energy loss, contact time");
  struct Options {
    std::string v;
    double b = 0.0, dt = 0.0, steps_per_contact = core::default_steps_per_contact;
    std::vector<double> law;  // the law's parameters, in the order of its table
    bool json = false;
    std::string onset = "none";
    double phase = 0.0;
  };
  auto o = std::make_shared<Options>();
  // One option per parameter of the default law, with the law's own default, unit and description.
  const core::ModelSpec default_model;
  const auto parameters = sim::contact::law_parameters(default_model.law);
  o->law.resize(parameters.size());  // sized once: the options below hold references into it
  cmd->add_option("--v", o->v,
                  "relative speed: reduced (e.g. 3.2e-4) or with unit (e.g. 52cm/s, paper sigma and c)")
      ->required();
  cmd->add_option("--b", o->b, "impact parameter, sigma (0 = head-on, < 2)")
      ->check(CLI::Range(0.0, 2.0))
      ->capture_default_str();
  for (std::size_t k = 0; k < parameters.size(); ++k) {
    o->law[k] = parameters[k].fallback;
    cmd->add_option(fmt::format("--{}", parameters[k].key), o->law[k],
                    fmt::format("{}, {}", parameters[k].help, parameters[k].unit))
        ->capture_default_str();
  }
  cmd->add_option("--dt", o->dt, "time step, tau (default: auto)");
  cmd->add_option("--steps-per-contact", o->steps_per_contact, "auto dt = t_c / this")->capture_default_str();
  cmd->add_option("--onset", o->onset, "the contact's onset: none or exact (run.onset)")
      ->check(CLI::IsMember({"none", "exact"}))
      ->capture_default_str();
  cmd->add_option(
         "--phase", o->phase,
         "where the onset falls in a step: the surfaces meet this fraction of a step before a step's end")
      ->check(CLI::Range(0.0, 0.999999))
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "one JSON object");
  cmd->callback([o, parameters, &status] {
    core::ModelSpec model;
    model.params = core::ParamTable("collide");
    for (std::size_t k = 0; k < parameters.size(); ++k)
      model.params.set(std::string(parameters[k].key), o->law[k]);
    sim::CollisionSetup setup;
    setup.v = core::parse_velocity(o->v, core::Units{}, "--v");
    if (!(setup.v > 0.0)) throw InputError(fmt::format("--v {}: the relative speed must be > 0", o->v));
    setup.b = o->b;
    setup.law = sim::contact::make_law(model);
    if (o->dt > 0.0) setup.dt = o->dt;
    setup.steps_per_contact = o->steps_per_contact;
    setup.onset = o->onset == "exact" ? core::Onset::exact : core::Onset::none;
    setup.phase = o->phase;
    const auto r = sim::collide(setup);
    if (o->json) {
      nlohmann::json j{{"v", setup.v},
                       {"b", setup.b},
                       {"eps_n", r.eps_n},
                       {"eps_t", number_or_null(r.eps_t)},
                       {"energy_ratio", r.energy_ratio},
                       {"energy_ratio_translational", r.energy_ratio_translational},
                       {"energy_ratio_rotational", r.energy_ratio_rotational},
                       {"contact_time", r.contact_time},
                       {"max_overlap", r.max_overlap},
                       {"dt", r.dt}};
      if (setup.onset != core::Onset::none) j["onset"] = o->onset;
      fmt::print("{}\n", j.dump());
    } else {
      std::string law;
      for (std::size_t k = 0; k < parameters.size(); ++k)
        law += fmt::format(", {} = {:.4g}", parameters[k].key, o->law[k]);
      fmt::print("v = {:.6g} sigma/tau, b = {:.4g} sigma{}, dt = {:.5g} tau\n", setup.v, setup.b, law, r.dt);
      fmt::print("  eps_n                    {:.6f}\n", r.eps_n);
      fmt::print("  eps_t                    {}\n",
                 std::isfinite(r.eps_t) ? fmt::format("{:.6f}", r.eps_t) : "n/a");
      fmt::print("  E_final/E_initial        {:.6f}  (translational {:.6f}, rotational {:.6f})\n",
                 r.energy_ratio, r.energy_ratio_translational, r.energy_ratio_rotational);
      fmt::print("  contact time             {:.6g} tau\n", r.contact_time);
      fmt::print("  largest overlap          {:.6g} sigma\n", r.max_overlap);
    }
    status = 0;
  });
}

}  // namespace gb::app
