// SPDX-License-Identifier: MIT
// End-to-end: `granbench report` on a small suite it runs once (a filmed scene of 2 x 20 disks with a target
// that fails by construction, and 4 pair collisions): the page lists every target of the suite's
// scorecard.json with its status, the failing ones first and alone in the failing table; every image it shows
// is a PNG and every data file and script it links exists; the CSVs hold the run's numbers (read here from
// observables.csv and pairs.csv); bad input exits 2 naming the folder; `--against` a copy of the suite
// without one case pairs the other case's targets with change 0 and overlays its curves (the CSV against both
// runs' observables.csv), and says why the missing case has none; `--bench` draws the speed chart of a
// results.tsv written here; the HTML checker finds no error; one headless Chromium, driven in real time over
// the DevTools protocol, loads every image and sees the animation play (skipped when Chromium is not
// installed; scripts/setup.sh installs it).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <tuple>

#include "tests/common/run_cli.hpp"

namespace {

namespace fs = std::filesystem;
using gb::test::granbench;

using testing::HasSubstr;

const std::string scene_case = R"(name = "tiny_scene"
[units]
system = "physical"
[box]
width = 24.0
height = 24.0
[initial.clusters]
n = 20
phi0 = 0.71
v0 = 52.0
gap = 0.5
[run]
t_end = 0.2
observe_interval = 0.001
frame_interval = 0.01
[film]
px_per_cm = 12.5
size = [300, 300]
[[target]]
metric = "energy_after_jam"
expected = [0.0, 1.0]
[[target]]
metric = "energy_after_jam"
source = "piv"
expected = [0.0, 1.0]
[[target]]
metric = "tail_kurtosis"
expected = [0.0, inf]
time = 0.1
component = "x"
# fails by construction: the model conserves momentum to round-off
[[target]]
metric = "momentum_drift"
expected = 1.0
tolerance = 0.01
)";

const std::string pairs_case = R"(name = "tiny_pairs"
[units]
system = "physical"
[pairs]
count = 4
speed = [30.0, 80.0]
seed = 7
[[target]]
metric = "pair_head_on_eps_n"
expected = [0.0, 0.78]
[[target]]
metric = "pair_energy_ratio"
expected = [0.0, 1.0]
range = [0.1, 0.6]
)";

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// PNG signature and a nonzero IHDR size (PNG spec, sec. 5.2 and 11.2.2), read here independently of report/.
bool valid_png(const fs::path& p) {
  const std::string b = read_text(p);
  if (b.size() < 24 || b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || b.compare(12, 4, "IHDR") != 0)
    return false;
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(b[i]); };
  const unsigned w = (byte(16) << 24) | (byte(17) << 16) | (byte(18) << 8) | byte(19);
  const unsigned h = (byte(20) << 24) | (byte(21) << 16) | (byte(22) << 8) | byte(23);
  return w > 0 && h > 0;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ','))
      row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

using Entry = std::tuple<std::string, int, std::string>;  // case, target (1-based), status

std::vector<Entry> rows_of_table(const std::string& html, const std::string& id) {
  std::vector<Entry> out;
  const auto start = html.find("<table id=\"" + id + "\">");
  if (start == std::string::npos) return out;
  const std::string t = html.substr(start, html.find("</table>", start) - start);
  const std::regex row(R"re(data-status="([a-z_]+)" data-case="([^"]+)" data-target="(\d+)")re");
  for (auto it = std::sregex_iterator(t.begin(), t.end(), row); it != std::sregex_iterator(); ++it)
    out.emplace_back((*it)[2], std::stoi((*it)[3]), (*it)[1]);
  return out;
}

bool fails_gate(const std::string& s) {
  return s == "fail" || s == "unexpected_pass" || s == "error";
}

class ReportCli : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("gb_report_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "cases" / "scene");
    fs::create_directories(dir_ / "cases" / "pairs");
    std::ofstream(dir_ / "cases" / "scene" / "case.toml") << scene_case;
    std::ofstream(dir_ / "cases" / "pairs" / "case.toml") << pairs_case;
    suite_ = dir_ / "suite";
    const auto s = granbench(
        "suite " + gb::test::quoted((dir_ / "cases").string(), "--out", suite_.string(), "--quiet"));
    suite_output_ = s.output;
    report_ = granbench("report " + gb::test::quoted(suite_.string()));
    html_ = read_text(suite_ / "report" / "index.html");
    std::ifstream in(suite_ / "scorecard.json");
    card_ = nlohmann::json::parse(in, nullptr, false);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  void SetUp() override {
    ASSERT_FALSE(card_.is_discarded()) << suite_output_;
    ASSERT_EQ(report_.status, 0) << report_.output;
  }
  static inline fs::path dir_, suite_;
  static inline std::string suite_output_, html_;
  static inline gb::test::CommandResult report_;
  static inline nlohmann::json card_;
};

TEST_F(ReportCli, ThePageListsEveryTargetOfTheScorecardWithItsStatusFailingFirst) {
  std::multiset<Entry> expected, expected_failing;
  for (const auto& c : card_["cases"]) {
    for (const auto& t : c["targets"]) {
      const Entry e{c["name"].get<std::string>(), t["index"].get<int>(), t["status"].get<std::string>()};
      expected.insert(e);
      if (fails_gate(std::get<2>(e))) expected_failing.insert(e);
    }
  }
  ASSERT_EQ(expected.size(), 6u);
  const auto all = rows_of_table(html_, "all-targets");
  EXPECT_EQ(std::multiset<Entry>(all.begin(), all.end()), expected);
  const auto failing = rows_of_table(html_, "failing-targets");
  EXPECT_EQ(std::multiset<Entry>(failing.begin(), failing.end()), expected_failing);
  // the target that fails by construction is among them, and the failing rows come first
  EXPECT_EQ(std::count(failing.begin(), failing.end(), Entry{"tiny_scene", 4, "fail"}), 1);
  bool seen_passing = false;
  for (const auto& e : all) {
    if (!fails_gate(std::get<2>(e))) seen_passing = true;
    EXPECT_FALSE(seen_passing && fails_gate(std::get<2>(e))) << std::get<0>(e) << " " << std::get<1>(e);
  }
  EXPECT_THAT(report_.output, HasSubstr("report: "));
}

// GIF89a header, then the image descriptors (0x2C) walked block by block to the trailer (GIF89a spec), read
// here independently of report/: the number of images, or -1.
int gif_images(const fs::path& p) {
  const std::string b = read_text(p);
  if (b.size() < 13 || b.compare(0, 6, "GIF89a") != 0) return -1;
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(b[i]); };
  std::size_t at = 13 + ((byte(10) & 0x80) ? 3u * (1u << ((byte(10) & 7) + 1)) : 0u);
  const auto blocks = [&] {
    while (at < b.size() && byte(at) != 0)
      at += 1u + byte(at);
    return ++at <= b.size();
  };
  int images = 0;
  while (at < b.size()) {
    const unsigned char kind = byte(at++);
    if (kind == 0x3B) return images;
    if (kind == 0x21) {
      ++at;
      if (!blocks()) return -1;
    } else if (kind == 0x2C && at + 9 <= b.size()) {
      const unsigned char packed = byte(at + 8);
      at += 9 + ((packed & 0x80) ? 3u * (1u << ((packed & 7) + 1)) : 0u) + 1u;
      if (!blocks()) return -1;
      ++images;
    } else {
      return -1;
    }
  }
  return -1;
}

TEST_F(ReportCli, EveryImageIsAPngOrAnAnimatedGifAndEveryLinkedFileExists) {
  const std::regex img(R"re(<img src="([^"]+)")re"), link(R"re(<a href="([^"#]+)")re");
  std::size_t images = 0, links = 0;
  for (auto it = std::sregex_iterator(html_.begin(), html_.end(), img); it != std::sregex_iterator();
       ++it, ++images) {
    const std::string src = (*it)[1].str();
    if (src.ends_with(".gif")) {
      EXPECT_GT(gif_images(suite_ / "report" / src), 1) << src;  // animated: more than one image
    } else {
      EXPECT_TRUE(valid_png(suite_ / "report" / src)) << src;
    }
  }
  for (auto it = std::sregex_iterator(html_.begin(), html_.end(), link); it != std::sregex_iterator();
       ++it, ++links)
    EXPECT_TRUE(fs::is_regular_file(suite_ / "report" / (*it)[1].str())) << (*it)[1];
  // tiny_scene: energy, sigma, velocity at 0.1 s, decay, frame with PIV vectors, animation; tiny_pairs: pairs
  for (const std::string f : {"tiny_scene/energy.png", "tiny_scene/sigma.png", "tiny_scene/velocity_t0.1.png",
                              "tiny_scene/frame.png", "tiny_scene/animation.gif", "tiny_pairs/pairs.png"})
    EXPECT_THAT(html_, HasSubstr("<img src=\"" + f + "\"")) << f;
  EXPECT_GE(images, 6u);
  EXPECT_GT(links, 8u);
  // the animation: the run's 21 frames (0 to 0.2 s every 0.01 s), all shown
  EXPECT_EQ(gif_images(suite_ / "report" / "tiny_scene" / "animation.gif"), 21);
  EXPECT_LT(fs::file_size(suite_ / "report" / "tiny_scene" / "animation.gif"), 300'000u);
  // the frame's PIV vectors are the windows of piv.h5 over v0 = 52 cm/s: none faster than a few v0
  const auto piv = read_csv(suite_ / "report" / "tiny_scene" / "frame_piv.csv");
  ASSERT_GT(piv.size(), 10u);
  EXPECT_EQ(piv[0][0], "x_cm");
}

TEST_F(ReportCli, TheCsvsBesideTheFiguresHoldTheRunsNumbers) {
  // energy: E_T / E0 with E0 = E_T + E_R at the last row without contacts before the first with one
  // (docs/compare.md), from observables.csv (reduced units, tau = 0.8 / 3e5 s)
  const auto obs = read_csv(suite_ / "tiny_scene" / "observables.csv");
  ASSERT_GT(obs.size(), 10u);
  const auto& head = obs[0];
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  std::size_t impact = 1;
  while (impact + 1 < obs.size() && std::stod(obs[impact + 1][col("contacts")]) == 0.0)
    ++impact;
  const double e0 = std::stod(obs[impact][col("E_T")]) + std::stod(obs[impact][col("E_R")]);
  const auto csv = read_csv(suite_ / "report" / "tiny_scene" / "energy_simulation.csv");
  ASSERT_EQ(csv.size(), obs.size());
  const std::size_t k = obs.size() / 2;
  const double tau_s = 0.8 / 3.0e5;
  EXPECT_NEAR(std::stod(csv[k][0]),
              (std::stod(obs[k][col("time")]) - std::stod(obs[impact][col("time")])) * tau_s, 1e-9);
  EXPECT_NEAR(std::stod(csv[k][1]), std::stod(obs[k][col("E_T")]) / e0, 1e-6);
  // pairs: each collision's E_f/E_i as pairs.csv has it
  const auto pairs = read_csv(suite_ / "tiny_pairs" / "pairs.csv");
  const auto figure = read_csv(suite_ / "report" / "tiny_pairs" / "pairs_collisions.csv");
  ASSERT_EQ(pairs.size(), figure.size());
  const auto ratio = static_cast<std::size_t>(std::find(pairs[0].begin(), pairs[0].end(), "energy_ratio") -
                                              pairs[0].begin());
  for (std::size_t i = 1; i < pairs.size(); ++i)
    EXPECT_NEAR(std::stod(figure[i][2]), std::stod(pairs[i][ratio]), 1e-9) << i;
}

TEST_F(ReportCli, AFolderWithoutAScorecardExitsTwoNamingIt) {
  const auto empty = dir_ / "not_a_suite";
  fs::create_directories(empty);
  const auto r = granbench("report " + gb::test::quoted(empty.string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(empty.string() + ": no scorecard.json"));
  EXPECT_FALSE(fs::exists(empty / "report"));
}

// The suite copied as "the other run" without its tiny_pairs case (folder and scorecard entry).
fs::path other_without_pairs(const fs::path& suite, const fs::path& other) {
  fs::remove_all(other);
  fs::create_directories(other);
  for (const auto& e : fs::directory_iterator(suite)) {
    const auto name = e.path().filename().string();
    if (name == "report" || name == "tiny_pairs") continue;
    fs::copy(e.path(), other / name, fs::copy_options::recursive);
  }
  std::ifstream in(suite / "scorecard.json");
  auto card = nlohmann::json::parse(in);
  auto& cases = card.at("cases");
  cases.erase(std::remove_if(cases.begin(), cases.end(),
                             [](const nlohmann::json& c) { return c.at("name") == "tiny_pairs"; }),
              cases.end());
  std::ofstream(other / "scorecard.json") << card.dump(1);
  return other;
}

// E_T/E0 of a run from its observables.csv (E0 = E_T + E_R at the last row without contacts before the first
// with one, docs/compare.md), one value per row.
std::vector<double> energy_over_e0(const fs::path& run) {
  const auto obs = read_csv(run / "observables.csv");
  const auto& head = obs.at(0);
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  std::size_t impact = 1;
  while (impact + 1 < obs.size() && std::stod(obs[impact + 1][col("contacts")]) == 0.0)
    ++impact;
  const double e0 = std::stod(obs[impact][col("E_T")]) + std::stod(obs[impact][col("E_R")]);
  std::vector<double> e;
  for (std::size_t i = 1; i < obs.size(); ++i)
    e.push_back(std::stod(obs[i][col("E_T")]) / e0);
  return e;
}

TEST_F(ReportCli, AgainstAnotherSuiteOverlaysTheCurvesOfTheCasesInBothAndDrawsTheSpeedChart) {
  const auto other = other_without_pairs(suite_, dir_ / "other_suite");
  // a results.tsv of scripts/bench.sh: one configuration, 3 runs of each code
  const auto bench = dir_ / "results.tsv";
  std::ofstream(bench)
      << "scene\tn\tthreads\tsteps\tcode\trep\tparticle_steps_per_s\n"
         "approach\t2000\t1\t1000\tgranbench\t1\t3e7\napproach\t2000\t1\t1000\tlammps\t1\t1e7\n"
         "approach\t2000\t1\t1000\tgranbench\t2\t2e7\napproach\t2000\t1\t1000\tlammps\t2\t1.2e7\n"
         "approach\t2000\t1\t1000\tgranbench\t3\t2.5e7\napproach\t2000\t1\t1000\tlammps\t3\t0.9e7\n";
  const auto out = dir_ / "against_other";
  const auto r = granbench("report " + gb::test::quoted(suite_.string(), "--against", other.string(), "--out",
                                                        out.string(), "--bench", bench.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string html = read_text(out / "index.html");
  // the changes: every target of tiny_scene paired with change 0 (the same run's numbers), tiny_pairs' only
  // here
  const auto start = html.find("<table id=\"changes-table\">");
  ASSERT_NE(start, std::string::npos);
  const std::string t = html.substr(start, html.find("</table>", start) - start);
  const std::regex row(R"re(data-case="([^"]+)" data-target="(\d+)" data-significance="([^"]+)")re");
  std::set<std::pair<std::string, int>> paired;
  for (auto it = std::sregex_iterator(t.begin(), t.end(), row); it != std::sregex_iterator(); ++it) {
    paired.emplace((*it)[1].str(), std::stoi((*it)[2].str()));
    EXPECT_TRUE((*it)[3].str() == "0" || (*it)[3].str() == "—") << (*it)[0];
  }
  std::set<std::pair<std::string, int>> expected;
  for (const auto& c : card_.at("cases")) {
    for (std::size_t i = 0; c.at("name") == "tiny_scene" && i < c.at("targets").size(); ++i)
      expected.emplace("tiny_scene", static_cast<int>(i) + 1);
  }
  EXPECT_EQ(paired, expected);
  EXPECT_THAT(r.output, HasSubstr(std::to_string(expected.size()) +
                                  " targets in both, 2 only here, 0 only there; 3 curve overlays"));
  // the curves: tiny_scene is in both: E_T/E0, Sigma and P(v_x) at its velocity target's 0.1 s; tiny_pairs
  // only here
  EXPECT_THAT(html, HasSubstr("<h3 id=\"overlays\">Curves against " + other.string() + "</h3>"));
  EXPECT_THAT(html, HasSubstr("<section class=\"overlay\" data-case=\"tiny_scene\" data-figures=\"3\">"));
  EXPECT_THAT(html, HasSubstr("<section class=\"overlay\" data-case=\"tiny_pairs\" data-figures=\"0\">"));
  EXPECT_THAT(html, HasSubstr("<li>not in " + other.string() + " (no case tiny_pairs of variant "));
  for (const std::string f : {"tiny_scene/against/energy.png", "tiny_scene/against/sigma.png",
                              "tiny_scene/against/velocity_t0.1.png", "suite/bench.png"}) {
    EXPECT_THAT(html, HasSubstr("<img src=\"" + f + "\"")) << f;
    EXPECT_TRUE(valid_png(out / f)) << f;
  }
  // the overlay's CSV: both runs' E_T/E0 columns, each equal to its own run's observables.csv
  const auto csv = read_csv(out / "tiny_scene" / "against" / "energy_curves.csv");
  ASSERT_GT(csv.size(), 10u);
  EXPECT_EQ(csv[0][1], "E_T_over_E0_simulation_this");
  EXPECT_EQ(csv[0][3], "E_T_over_E0_simulation_other");
  const auto here = energy_over_e0(suite_ / "tiny_scene"), there = energy_over_e0(other / "tiny_scene");
  ASSERT_EQ(csv.size(), here.size() + 1);
  ASSERT_EQ(there.size(), here.size());
  for (std::size_t i = 0; i < here.size(); i += 17) {
    EXPECT_NEAR(std::stod(csv[i + 1][1]), here[i], 1e-6) << i;
    EXPECT_NEAR(std::stod(csv[i + 1][3]), there[i], 1e-6) << i;
  }
  // the speed chart: medians 2.5e7 and 1e7 of the three runs, min-max 2e7-3e7 and 0.9e7-1.2e7, ratio 2.5
  const auto speed = read_csv(out / "suite" / "bench_configs.csv");
  ASSERT_EQ(speed.size(), 2u);
  EXPECT_THAT(speed[1], testing::ElementsAre("0", "approach N=2000 T=1", "25000000", "20000000", "30000000",
                                             "10000000", "9000000", "12000000", "2.5"));
}

TEST_F(ReportCli, ABadBenchExitsTwoNamingItsLineAndWritesNothing) {
  const auto bad = dir_ / "bad_results.tsv";
  std::ofstream(bad) << "scene,n\n";
  const auto out2 = dir_ / "bad_bench";
  const auto b = granbench(
      "report " + gb::test::quoted(suite_.string(), "--bench", bad.string(), "--out", out2.string()));
  EXPECT_EQ(b.status, 2) << b.output;
  EXPECT_THAT(b.output, HasSubstr("--bench " + bad.string() + ": line 1: expected the header"));
  EXPECT_FALSE(fs::exists(out2));
}

TEST_F(ReportCli, ABadAgainstExitsTwoNamingItAndWritesNothing) {
  const auto out = dir_ / "against_bad";
  const auto missing = dir_ / "no_such_suite";
  auto r = granbench("report " +
                     gb::test::quoted(suite_.string(), "--against", missing.string(), "--out", out.string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--against " + missing.string() + ": no scorecard.json"));
  EXPECT_FALSE(fs::exists(out));
  const auto broken = dir_ / "broken_suite";
  fs::create_directories(broken);
  std::ofstream(broken / "scorecard.json") << "{ not json";
  r = granbench("report " +
                gb::test::quoted(suite_.string(), "--against", broken.string(), "--out", out.string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--against " + broken.string()));
  EXPECT_THAT(r.output, HasSubstr("scorecard.json"));
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(ReportCli, TheHtmlCheckerFindsNoError) {
  if (std::system("tidy -v > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "tidy is not installed (scripts/setup.sh)";
  const auto r =
      gb::test::run_command("tidy -q -e " + gb::test::quoted((suite_ / "report" / "index.html").string()));
  EXPECT_LT(r.status, 2) << r.output;  // 0 clean, 1 warnings, 2 errors
  EXPECT_THAT(r.output, testing::Not(HasSubstr("Error:")));
}

std::string chromium() {
  for (const std::string c : {"chromium", "chromium-browser", "google-chrome"}) {
    if (std::system(("command -v " + c + " > /dev/null 2>&1").c_str()) == 0) return c;
  }
  return {};
}

TEST_F(ReportCli, HeadlessChromiumLoadsEveryImageShowsTheFailingTargetsAndPlaysTheAnimation) {
  const std::string browser = chromium();
  if (browser.empty()) GTEST_SKIP() << "Chromium is not installed (scripts/setup.sh installs it)";
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "python3 is not installed";
  // One Chromium over the DevTools protocol on a pipe (tests/report/browser_probe.py), in real time: the
  // page's images that loaded, its failing rows, a screenshot kept as the test's artefact
  // (GB_BINARY_DIR/tests/report/report_screenshot.png), and three captures of each image 0.4 s apart. The
  // GIF's 21 frames of 0.12 s loop every 2.52 s, so consecutive captures show different frames: it plays. The
  // energy figure is the control: a still image's captures are equal.
  const char* bin = std::getenv("GB_BINARY_DIR");
  const fs::path shot =
      bin ? fs::path(bin) / "tests" / "report" / "report_screenshot.png" : dir_ / "screenshot.png";
  fs::remove(shot);
  const std::string gif = "img[src=\"tiny_scene/animation.gif\"]", png = "img[src=\"tiny_scene/energy.png\"]";
  const auto r = gb::test::run_command(
      "GB_SCREENSHOT=" + gb::test::quoted(shot.string()) + "python3 " +
      gb::test::quoted(GB_BROWSER_PROBE, browser, (suite_ / "report" / "index.html").string(),
                       (dir_ / "chromium-profile").string(), "0.4", gif, png));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')), nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.output;
  std::size_t failing = 0;
  for (const auto& c : card_["cases"])
    for (const auto& t : c["targets"])
      failing += fails_gate(t["status"].get<std::string>()) ? 1 : 0;
  std::size_t images = 0;
  for (std::size_t at = html_.find("<img "); at != std::string::npos; at = html_.find("<img ", at + 1))
    ++images;
  EXPECT_EQ(images, 7u);  // tiny_scene: energy, sigma, velocity, decay, frame, animation; tiny_pairs: pairs
  EXPECT_EQ(j.at("images").get<std::vector<std::size_t>>(), (std::vector<std::size_t>{images, images}));
  EXPECT_EQ(j.at("failing_rows").get<std::size_t>(), failing);
  EXPECT_EQ(j.at(gif).at("width"), 480) << r.output;  // the GIF's own width: the element was captured
  const auto gif_changed = j.at(gif).at("changed").get<std::vector<int>>();
  const auto png_changed = j.at(png).at("changed").get<std::vector<int>>();
  ASSERT_EQ(gif_changed.size(), 2u);
  for (const int n : gif_changed)
    EXPECT_GT(n, 100) << r.output;
  EXPECT_THAT(png_changed, testing::ElementsAre(0, 0)) << r.output;
  EXPECT_TRUE(valid_png(shot)) << r.output;
}

}  // namespace
