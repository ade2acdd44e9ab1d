// SPDX-License-Identifier: MIT
// The curve overlays of `granbench report DIR --against OTHER` (report/overlay.hpp) on two runs built in code
// with known curves: the CSV of each figure holds both runs' columns, each equal to the curve worked out here
// (E_T/E0 = 1 - K (t - t_impact)^{3/2} with a different K, impact and length per run; P(v_x) of known
// velocities counted by hand over the shared bins); the scripts draw this run solid and the other dashed with
// both labels; the page lists the overlays and says why a case has none (write_report on scorecards without
// run folders: a lone scorecard, a case only in this run, a case without its folder here).
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/case.hpp"
#include "report/overlay.hpp"
#include "report/page.hpp"
#include "report/report.hpp"

namespace gb::report {
namespace overlay_test {

namespace fs = std::filesystem;
using testing::HasSubstr;

const std::string overlay_toml = R"(name = "synthetic"
[box]
width = 1200.0
height = 1200.0
[initial.clusters]
n = 300
phi0 = 0.71
v0 = 1.6e-4
[run]
t_end = 100.0
frame_interval = 5.0
)";

constexpr double v0 = 1.6e-4;

// Observations every 1 tau from 0 to `last`; contacts from `impact + 1` on, so the impact is the row
// t = impact; after it E_T = E0 (1 - k (t - impact)^{3/2}), E_R = 0. Frames at impact + {-8, 0, 8} with 64
// disks of v_x = scale v0 (j - 31.5) / 8.
compare::RunData overlay_run(int last, int impact, double k, double e0, double scale) {
  compare::RunData run;
  run.resolved = core::parse_case(overlay_toml, "synthetic.toml");
  compare::SimData sim;
  for (int i = 0; i <= last; ++i) {
    const double since = std::max(0, i - impact);
    sim.obs.t.push_back(i);
    sim.obs.E_T.push_back(e0 * (1.0 - k * std::pow(since, 1.5)));
    sim.obs.E_R.push_back(0.0);
    sim.obs.contacts.push_back(i > impact ? 10.0 : 0.0);
    sim.obs.momentum_x.push_back(0.0);
    sim.obs.momentum_y.push_back(0.0);
    sim.obs.angular_momentum.push_back(0.0);
  }
  for (const int at : {impact - 8, impact, impact + 8}) {
    compare::SimFrame fr;
    fr.t = at;
    for (int j = 0; j < 64; ++j) {
      fr.x.push_back(10.0 + j);
      fr.y.push_back(20.0);
      fr.vx.push_back(scale * v0 * (j - 31.5) / 8.0);
      fr.vy.push_back(0.0);
      fr.omega.push_back(0.0);
    }
    sim.frames.push_back(fr);
  }
  sim.radius.assign(64, 1.0);
  sim.box_width = sim.box_height = 1200.0;
  run.sim = sim;
  return run;
}

compare::CaseScore overlay_score() {
  compare::CaseScore c;
  c.name = "synthetic";
  compare::TargetScore tail;
  tail.target.metric = "tail_kurtosis";
  tail.target.keys["time"].value = 8.0;
  tail.target.keys["component"].value = std::string("x");
  tail.score.status = compare::Status::pass;
  tail.score.measured.value = 1.8;
  c.targets.push_back(tail);
  return c;
}

fs::path overlay_dir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / fmt::format("gb_report_overlay_{}_{}", ::getpid(), name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::vector<double>> overlay_csv(const fs::path& file, std::string* header) {
  std::ifstream in(file);
  EXPECT_TRUE(in) << file;
  std::string line;
  std::getline(in, line);
  *header = line;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ','))
      row.push_back(std::stod(cell));  // "nan" too
    rows.push_back(row);
  }
  return rows;
}

std::string overlay_text(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class ReportOverlay : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = overlay_dir(testing::UnitTest::GetInstance()->current_test_info()->name());
    // this run: 41 rows, impact at t = 2, K = 1e-3; the other: 31 rows, impact at t = 4, K = 2e-3, twice the
    // velocities (0.99 here: no value on a bin edge)
    here_ = overlay_run(40, 2, 1e-3, 5.0, 0.99);
    other_ = overlay_run(30, 4, 2e-3, 3.0, 2.0);
    score_ = overlay_score();
    figs_ =
        write_overlay_figures(OverlayRun{&here_, &score_, "this run (aaaa)"},
                              OverlayRun{&other_, &score_, "other run (bbbb)"}, dir_, "synthetic/against");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  compare::RunData here_, other_;
  compare::CaseScore score_;
  CaseFigures figs_;
};

TEST_F(ReportOverlay, TheEnergyCsvHoldsBothRunsCurvesSideBySide) {
  ASSERT_EQ(figs_.figures.size(), 3u) << ::testing::PrintToString(figs_.notes);
  EXPECT_EQ(figs_.figures[0].png, "synthetic/against/energy.png");
  EXPECT_THAT(figs_.figures[0].data, testing::ElementsAre("synthetic/against/energy_curves.csv"));
  std::string header;
  const auto rows = overlay_csv(dir_ / "synthetic" / "against" / "energy_curves.csv", &header);
  EXPECT_EQ(header,
            "t_simulation_this,E_T_over_E0_simulation_this,t_simulation_other,E_T_over_E0_simulation_other");
  ASSERT_EQ(rows.size(), 41u);  // the longer run; the other's 31 rows padded with nan
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double t = static_cast<double>(i);
    EXPECT_DOUBLE_EQ(rows[i][0], t - 2.0) << i;
    EXPECT_NEAR(rows[i][1], 1.0 - 1e-3 * std::pow(std::max(0.0, t - 2.0), 1.5), 1e-9) << i;
    if (i <= 30) {
      EXPECT_DOUBLE_EQ(rows[i][2], t - 4.0) << i;
      EXPECT_NEAR(rows[i][3], 1.0 - 2e-3 * std::pow(std::max(0.0, t - 4.0), 1.5), 1e-9) << i;
    } else {
      EXPECT_TRUE(std::isnan(rows[i][2]) && std::isnan(rows[i][3])) << i;
    }
  }
  const std::string gp = overlay_text(dir_ / "synthetic" / "against" / "energy.gp");
  // this run solid, the other dashed, each with its label
  EXPECT_THAT(gp, HasSubstr("using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'E_T/E_0 simulation, this run "
                            "(aaaa)' noenhanced"));
  EXPECT_THAT(gp,
              HasSubstr("using 3:4 with lines lw 2 dt 2 lc rgb '#1f77b4' title 'E_T/E_0 simulation, other "
                        "run (bbbb)' noenhanced"));
}

TEST_F(ReportOverlay, TheSigmaCsvHoldsBothRunsSigmaAfterTheirImpacts) {
  std::string header;
  const auto rows = overlay_csv(dir_ / "synthetic" / "against" / "sigma_curves.csv", &header);
  EXPECT_EQ(header, "t_simulation_this,Sigma_simulation_this,t_simulation_other,Sigma_simulation_other");
  ASSERT_EQ(rows.size(), 38u);  // this run: t - 2 = 1 ... 38; the other: t - 4 = 1 ... 26
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double t = static_cast<double>(i + 1);
    EXPECT_DOUBLE_EQ(rows[i][0], t);
    EXPECT_NEAR(rows[i][1], 1e-3 * std::pow(t, 1.5), 1e-9 * rows[i][1]);
    if (i < 26) {
      EXPECT_DOUBLE_EQ(rows[i][2], t);
      EXPECT_NEAR(rows[i][3], 2e-3 * std::pow(t, 1.5), 1e-9 * rows[i][3]);
    } else {
      EXPECT_TRUE(std::isnan(rows[i][3]));
    }
  }
  EXPECT_THAT(overlay_text(dir_ / "synthetic" / "against" / "sigma.gp"), HasSubstr("set logscale xy"));
}

TEST_F(ReportOverlay, BothRunsVelocitiesAreCountedOverTheSameBins) {
  std::string header;
  const auto rows = overlay_csv(dir_ / "synthetic" / "against" / "velocity_t8_curves.csv", &header);
  EXPECT_EQ(header,
            "vx_over_v0_simulation_this,density_simulation_this,vx_over_v0_simulation_other,"
            "density_simulation_other");
  // 64 disks each: 2 cbrt(64) = 8 bins over [-7.875, 7.875], the other run's widest |v_x| / v0; bin width
  // 1.96875. This run's v_x / v0 = 0.99 (j - 31.5) / 8 (no value on an edge) fill the 4 middle bins with 16
  // disks each; the other's (j - 31.5) / 4 all 8 bins with 8 each.
  ASSERT_EQ(rows.size(), 8u);
  const double width = 15.75 / 8.0;
  for (std::size_t b = 0; b < 8; ++b) {
    const double centre = -7.875 + (static_cast<double>(b) + 0.5) * width;
    EXPECT_NEAR(rows[b][0], centre, 1e-9) << b;
    EXPECT_DOUBLE_EQ(rows[b][0], rows[b][2]) << b;
    EXPECT_NEAR(rows[b][1], (b >= 2 && b < 6) ? 16.0 / (64.0 * width) : 0.0, 1e-9) << b;
    EXPECT_NEAR(rows[b][3], 8.0 / (64.0 * width), 1e-9) << b;
  }
  const std::string gp = overlay_text(dir_ / "synthetic" / "against" / "velocity_t8.gp");
  EXPECT_THAT(gp, HasSubstr("using 3:($4 > 0 ? $4 : 1/0) with histeps lw 2 dt 2"));  // the log panel
}

TEST(ReportOverlayPage, ThePageListsTheOverlaysAndWhyACaseHasNone) {
  Page p;
  p.suite_dir = "suite";
  Comparison c;
  c.against = "old";
  Figure f;
  f.png = "a/against/energy.png";
  f.script = "a/against/energy.gp";
  f.data = {"a/against/energy_curves.csv"};
  f.title = "E_T/E0 since the impact, both runs";
  c.overlays.push_back(CaseOverlay{"a", "full", {f}, {}});
  c.overlays.push_back(
      CaseOverlay{"b", "full", {}, {"not in old (no case b of variant full): no curve overlays"}});
  p.comparison = c;
  const std::string html = render_html(p);
  EXPECT_THAT(html, HasSubstr("<h3 id=\"overlays\">Curves against old</h3>"));
  EXPECT_THAT(html, HasSubstr("<section class=\"overlay\" data-case=\"a\" data-figures=\"1\">"));
  EXPECT_THAT(html, HasSubstr("<img src=\"a/against/energy.png\""));
  EXPECT_THAT(html, HasSubstr("<section class=\"overlay\" data-case=\"b\" data-figures=\"0\">"));
  EXPECT_THAT(html, HasSubstr("<li>not in old (no case b of variant full): no curve overlays</li>"));
}

// A scorecard of cases without run folders (the report then draws nothing: fast).
compare::Scorecard overlay_card(const std::vector<std::string>& names, const std::string& run_dir = {}) {
  compare::Scorecard card;
  card.provenance.git_commit = "0123456789abcdef";
  for (const auto& n : names) {
    compare::CaseScore c;
    c.name = n;
    c.variant = "ci";
    c.run_dir = run_dir;
    compare::TargetScore t;
    t.target.metric = "energy_after_jam";
    t.score.status = compare::Status::pass;
    t.score.measured.value = 0.1;
    t.score.measured.uncertainty = 0.01;
    c.targets.push_back(t);
    card.cases.push_back(c);
  }
  return card;
}

TEST(ReportOverlaySuite, ALoneScorecardGivesOneNoteAndNoOverlayEvenWhenItsAbsoluteRunDirExists) {
  const auto dir = overlay_dir("lone");
  fs::create_directories(dir / "suite");
  compare::write_scorecard(dir / "suite" / "scorecard.json", overlay_card({"a", "b"}));
  // the folder the other scorecard once named holds a run (a later one, for all the report knows): not used
  fs::create_directories(dir / "elsewhere");
  std::ofstream(dir / "elsewhere" / "trajectory.h5") << "";
  fs::create_directories(dir / "lone");
  compare::write_scorecard(dir / "lone" / "scorecard.json",
                           overlay_card({"a"}, (dir / "elsewhere").string()));
  ReportOptions o;
  o.suite_dir = dir / "suite";
  o.against = dir / "lone" / "scorecard.json";
  const auto r = write_report(o);
  ASSERT_TRUE(r.page.comparison);
  EXPECT_TRUE(r.page.comparison->overlays.empty());
  ASSERT_EQ(r.page.comparison->overlay_notes.size(), 1u);
  EXPECT_THAT(r.page.comparison->overlay_notes[0],
              HasSubstr("no run folder of any case beside its scorecard.json"));
  EXPECT_EQ(r.page.comparison->rows.size(), 1u);  // the table of changes is still there: a paired
  fs::remove_all(dir);
}

TEST(ReportOverlaySuite, ACaseOnlyHereOrWithoutItsFolderSaysWhy) {
  const auto dir = overlay_dir("reasons");
  fs::create_directories(dir / "suite");
  compare::write_scorecard(dir / "suite" / "scorecard.json", overlay_card({"a", "b"}));
  fs::create_directories(dir / "other" / "a");
  std::ofstream(dir / "other" / "a" / "trajectory.h5") << "";  // a run folder of a, beside its scorecard
  compare::write_scorecard(dir / "other" / "scorecard.json", overlay_card({"a"}));
  ReportOptions o;
  o.suite_dir = dir / "suite";
  o.against = dir / "other";
  const auto r = write_report(o);
  ASSERT_TRUE(r.page.comparison);
  const auto& ov = r.page.comparison->overlays;
  ASSERT_EQ(ov.size(), 2u);
  EXPECT_EQ(ov[0].case_name, "a");
  EXPECT_TRUE(ov[0].figures.empty());
  EXPECT_THAT(ov[0].notes, testing::ElementsAre("no run folder of this run: no curve overlays"));
  EXPECT_EQ(ov[1].case_name, "b");
  EXPECT_TRUE(ov[1].figures.empty());
  EXPECT_THAT(ov[1].notes, testing::ElementsAre(HasSubstr("not in " + (dir / "other").string() +
                                                          " (no case b of variant ci): no curve overlays")));
  // the speed chart: none found beside the suite, so a note
  EXPECT_THAT(r.page.suite_notes, testing::Contains(HasSubstr("no benchmark results")));
  fs::remove_all(dir);
}

}  // namespace overlay_test
}  // namespace gb::report
