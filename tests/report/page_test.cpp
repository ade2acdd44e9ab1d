// SPDX-License-Identifier: MIT
// The page model and its HTML (report/page.hpp): which rows a scorecard yields, in which order, and that the
// page lists every target with its status, the failing ones first and alone in the failing table.
#include "report/page.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

namespace gb::report {
namespace {

using testing::HasSubstr;
using testing::Not;

compare::TargetScore target(int index, std::string metric, compare::Status status, double value, double u) {
  compare::TargetScore ts;
  ts.target.index = index;
  ts.target.metric = std::move(metric);
  ts.target.expected_lo = 0.05;
  ts.target.expected_hi = 0.2;
  ts.target.is_range = true;
  ts.score.status = status;
  ts.score.measured.value = value;
  ts.score.measured.uncertainty = u;
  ts.score.measured.uncertainty_method = "bootstrap";
  ts.score.z = status == compare::Status::pass ? 0.0 : 2.5;
  return ts;
}

// Two cases, five targets: one of each status, the failing ones last in the scorecard's order.
compare::Scorecard known_card() {
  compare::Scorecard card;
  card.provenance.code_version = "0.1.0 (abc1234)";
  card.provenance.git_commit = "abc1234def";
  card.provenance.date = "2026-01-02T03:04:05Z";
  card.provenance.host = "testhost";
  card.provenance.command = "granbench suite cases";
  card.provenance.jobs = 2;
  card.provenance.wall_time_s = 12.5;
  compare::CaseScore a;
  a.name = "alpha";
  a.variant = "ci";
  a.targets.push_back(target(0, "energy_after_jam", compare::Status::pass, 0.081, 0.004));
  auto known = target(1, "pair_energy_ratio", compare::Status::known_finding, 0.53, 0.1);
  known.target.expect = core::Expectation::fail;
  known.target.reason = "A = 10 <was> chosen for the clusters";
  a.targets.push_back(known);
  a.targets.push_back(target(2, "sigma_exponent", compare::Status::fail, 1.27, 0.07));
  compare::CaseScore b;
  b.name = "beta";
  b.variant = "ci";
  b.targets.push_back(target(0, "momentum_drift", compare::Status::pass, 1e-14, 1e-15));
  auto err = target(1, "tail_kurtosis", compare::Status::error, std::nan(""), std::nan(""));
  err.score.error = "no frames";
  b.targets.push_back(err);
  b.targets.push_back(target(2, "t_jam", compare::Status::unexpected_pass, 0.1, 0.01));
  card.cases = {a, b};
  return card;
}

TEST(ReportPage, RowsPutGateFailuresFirstThenKnownFindingsThenPassesKeepingTheCardsOrder) {
  const auto rows = target_rows(known_card());
  ASSERT_EQ(rows.size(), 6u);
  const std::vector<std::pair<std::string, compare::Status>> expected = {
      {"sigma_exponent", compare::Status::fail},   {"tail_kurtosis", compare::Status::error},
      {"t_jam", compare::Status::unexpected_pass}, {"pair_energy_ratio", compare::Status::known_finding},
      {"energy_after_jam", compare::Status::pass}, {"momentum_drift", compare::Status::pass}};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].metric, expected[i].first) << i;
    EXPECT_EQ(rows[i].status, expected[i].second) << i;
  }
  EXPECT_EQ(rows[0].case_name, "alpha");
  EXPECT_EQ(rows[0].index, 3);  // 1-based, as the scorecard writes it
  EXPECT_EQ(rows[0].value, "1.27 ± 0.07");
  EXPECT_EQ(rows[0].expected, "[0.05, 0.2]");
  EXPECT_EQ(rows[0].z, "2.50");
  EXPECT_EQ(rows[1].value, "—");
  EXPECT_EQ(rows[1].note, "no frames");
  EXPECT_EQ(rows[3].note, "A = 10 <was> chosen for the clusters");
  EXPECT_EQ(rows[4].note, "");
  EXPECT_EQ(rows[4].method, "bootstrap");
}

TEST(ReportPage, NumbersKeepFourSignificantDigitsAndNameInfinities) {
  EXPECT_EQ(format_number(0.081234), "0.08123");
  EXPECT_EQ(format_number(1.2e-13), "1.2e-13");
  EXPECT_EQ(format_number(-INFINITY), "-inf");
  EXPECT_EQ(format_number(INFINITY), "inf");
  EXPECT_EQ(escape_html("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
}

// The statuses of the table with id `id`, in page order (from the rows' data-status).
std::vector<std::string> statuses_in_table(const std::string& html, const std::string& id) {
  const auto start = html.find("<table id=\"" + id + "\">");
  EXPECT_NE(start, std::string::npos) << id;
  const auto end = html.find("</table>", start);
  const std::string table = html.substr(start, end - start);
  std::vector<std::string> out;
  const std::regex row("data-status=\"([a-z_]+)\"");
  for (auto it = std::sregex_iterator(table.begin(), table.end(), row); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  return out;
}

TEST(ReportPage, TheHtmlListsEveryTargetWithItsStatusAndTheFailingOnesAlone) {
  const auto card = known_card();
  const std::string html = render_html(make_page(card, "run/suite"));
  EXPECT_EQ(statuses_in_table(html, "all-targets"),
            (std::vector<std::string>{"fail", "error", "unexpected_pass", "known_finding", "pass", "pass"}));
  EXPECT_EQ(statuses_in_table(html, "failing-targets"),
            (std::vector<std::string>{"fail", "error", "unexpected_pass"}));
  EXPECT_EQ(statuses_in_table(html, "case-alpha-targets"),
            (std::vector<std::string>{"fail", "known_finding", "pass"}));
  EXPECT_EQ(statuses_in_table(html, "case-beta-targets"),
            (std::vector<std::string>{"error", "unexpected_pass", "pass"}));
  // the counts: 2 pass, 1 fail, 1 known finding, 1 unexpected pass, 1 error; the gate fails
  EXPECT_THAT(
      html,
      HasSubstr("<span class=\"all\">6 targets</span><span class=\"pass\">2 pass</span>"
                "<span class=\"fail\">1 fail</span><span class=\"known_finding\">1 known findings</span>"
                "<span class=\"fail\">1 unexpected passes</span><span class=\"fail\">1 errors</span>"));
  EXPECT_THAT(html, HasSubstr("gate: fail"));
  // provenance
  for (const std::string s : {"0.1.0 (abc1234)", "abc1234def", "2026-01-02T03:04:05Z", "testhost", "12.5 s"})
    EXPECT_THAT(html, HasSubstr("<td>" + s + "</td>")) << s;
  // the reason is escaped, and the page has no script (readable without JavaScript)
  EXPECT_THAT(html, HasSubstr("A = 10 &lt;was&gt; chosen"));
  EXPECT_THAT(html, Not(HasSubstr("<script")));
}

TEST(ReportPage, AllPassingSaysSoAndHasNoFailingTable) {
  auto card = known_card();
  card.cases.resize(1);
  card.cases[0].targets.erase(card.cases[0].targets.begin() + 2);  // drop the failing one
  const std::string html = render_html(make_page(card, "s"));
  EXPECT_THAT(html, Not(HasSubstr("id=\"failing-targets\"")));
  EXPECT_THAT(html, HasSubstr("None: every target passes or fails as recorded."));
  EXPECT_THAT(html, HasSubstr("gate: pass"));
}

TEST(ReportPage, FiguresAreLinkedWithTheirDataAndScript) {
  Page p = make_page(known_card(), "s");
  Figure f;
  f.png = "alpha/energy.png";
  f.script = "alpha/energy.gp";
  f.data = {"alpha/energy_simulation.csv"};
  f.title = "Energy";
  p.cases[0].figures.push_back(f);
  const std::string html = render_html(p);
  EXPECT_THAT(html, HasSubstr("<img src=\"alpha/energy.png\" alt=\"Energy\">"));
  EXPECT_THAT(html, HasSubstr("<a href=\"alpha/energy_simulation.csv\">energy_simulation.csv</a>"));
  EXPECT_THAT(html, HasSubstr("<a href=\"alpha/energy.gp\">energy.gp</a>"));
}

}  // namespace
}  // namespace gb::report
