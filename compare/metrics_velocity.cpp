// SPDX-License-Identifier: MIT
// Velocity-distribution metrics (paper Sec. III F, Fig. 8): the single-component distribution P(v_x) or
// P(v_y) at a time since the impact, in units of v0, from the simulation's disks or PIV's windows (weighted
// by their mass). The paper finds tails "consistent with an exponential form" at t = 0.5 s (Fig. 8c, d).
//
//   tail_alpha     alpha of P(v) ∝ exp(-(|v - center|/v_c)^alpha) over |v - center| > v_min (fits/tail.hpp)
//   tail_kurtosis  m4 / m2^2 (3: Gaussian, 6: two-sided exponential)
//   tail_aic_exponential_minus_gaussian   AIC(alpha = 1) - AIC(alpha = 2) over the same tail
//   ks_velocity    D = sup_v |F1(v) - F2(v)| against the other source or a reference sample
//
// Weights: PIV's masses are relative weights, not counts, so before any fit they are rescaled to sum to
// Kish's effective sample size n_eff = (sum w)^2 / sum w^2. Weighted means, ECDFs and the kurtosis are
// unchanged by the scale; the Fisher information and the log-likelihoods of the tail fit then count n_eff
// samples rather than pixels.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <numeric>
#include <sstream>

#include "compare/inputs.hpp"
#include "compare/metric.hpp"
#include "core/error.hpp"
#include "core/strings.hpp"
#include "fits/bootstrap.hpp"
#include "fits/series_csv.hpp"
#include "fits/tail.hpp"

namespace gb::compare {

namespace {

constexpr double default_resamples = 200.0;
constexpr std::uint64_t bootstrap_seed = 1;
constexpr double bootstrap_level = 0.95;
constexpr double min_resamples = 20.0;  // fewer give a standard deviation too noisy to score with

const std::vector<core::TargetSource> both_sources = {core::TargetSource::simulation,
                                                      core::TargetSource::piv};

KeySpec key(std::string name, KeyKind kind, std::string doc) {
  KeySpec k;
  k.name = std::move(name);
  k.kind = kind;
  k.doc = std::move(doc);
  return k;
}
KeySpec time_key() {
  KeySpec k = key("time", KeyKind::number,
                  "time since the impact, target units (s or tau); the paper's Fig. 8 uses 0.5 s");
  k.required = true;
  return k;
}
KeySpec component_key() {
  KeySpec k = key("component", KeyKind::text, "velocity component: \"x\" (the clusters' approach) or \"y\"");
  k.choices = {"x", "y"};
  return k;
}
KeySpec v_min_key() {
  KeySpec k = key("v_min", KeyKind::number,
                  "start of the tail: |v - center| > v_min, in units of v0 (0: the whole distribution)");
  k.default_number = 0.0;
  return k;
}
KeySpec center_key() {
  KeySpec k =
      key("center", KeyKind::text, "tail centre: \"mean\" (weighted mean of the samples) or \"zero\"");
  k.choices = {"mean", "zero"};
  return k;
}
KeySpec bootstrap_key(std::string doc) {
  KeySpec k = key("bootstrap", KeyKind::number, std::move(doc));
  k.default_number = default_resamples;
  return k;
}
KeySpec against_key() {
  KeySpec k = key("against", KeyKind::text,
                  "what P(v) is compared with: \"piv\" or \"simulation\" (the run's other source at the same "
                  "time) or \"reference\" (the CSV of key reference)");
  k.choices = {"piv", "simulation", "reference"};
  k.required = true;
  return k;
}
KeySpec reference_key() {
  return key("reference", KeyKind::text,
             "reference sample for against = \"reference\": another run's folder, or a CSV with header v or "
             "v,weight (v in units of v0, "
             "'#' comments), relative to the case file");
}

// The samples a target reads, with what the scorecard shows about them.
struct Input {
  fits::Samples s;
  double time_used = nan;  // since the impact, target units
  double n_eff = 0.0;      // Kish's effective sample size (n when unweighted)
};

double required_number(const MetricArgs& args, const std::string& key) {
  const auto v = args.number(key);
  if (!v) throw InputError(fmt::format("{}: {}: missing", args.target().label(), key));
  return *v;
}

// The weights rescaled to sum to n_eff = (sum w)^2 / sum w^2 (see the file's header).
void rescale_weights(fits::Samples& s, double& n_eff) {
  if (s.w.empty()) {
    n_eff = static_cast<double>(s.v.size());
    return;
  }
  const double W = std::accumulate(s.w.begin(), s.w.end(), 0.0);
  const double W2 = std::inner_product(s.w.begin(), s.w.end(), s.w.begin(), 0.0);
  n_eff = W * W / W2;
  for (double& w : s.w)
    w *= n_eff / W;
}

Input read_samples(const RunData& run, const MetricArgs& args, core::TargetSource source) {
  core::TargetSpec target = args.target();
  target.source = source;
  Input in;
  in.s = velocity_samples(run, target, required_number(args, "time"), args.text("component").at(0),
                          &in.time_used);
  rescale_weights(in.s, in.n_eff);
  return in;
}

Input read_samples(const RunData& run, const MetricArgs& args) {
  return read_samples(run, args, args.source());
}

std::size_t resamples_of(const MetricArgs& args, bool zero_allowed) {
  const double b = required_number(args, "bootstrap");
  const bool ok = b == std::floor(b) && (b >= min_resamples || (zero_allowed && b == 0.0)) && b <= 1e6;
  if (!ok) {
    throw InputError(fmt::format("{}: bootstrap = {:g}: expected a whole number of resamples >= {:g}{}",
                                 args.target().label(), b, min_resamples, zero_allowed ? ", or 0" : ""));
  }
  return static_cast<std::size_t>(b);
}

double weighted_mean(const fits::Samples& s) {
  if (s.w.empty()) return std::accumulate(s.v.begin(), s.v.end(), 0.0) / static_cast<double>(s.v.size());
  return std::inner_product(s.w.begin(), s.w.end(), s.v.begin(), 0.0) /
         std::accumulate(s.w.begin(), s.w.end(), 0.0);
}

fits::TailOptions tail_options(const MetricArgs& args, const fits::Samples& s) {
  fits::TailOptions o;
  o.v_min = required_number(args, "v_min");
  if (!(o.v_min >= 0.0)) {
    throw InputError(
        fmt::format("{}: v_min = {:g}: expected >= 0 (units of v0)", args.target().label(), o.v_min));
  }
  o.center = args.text("center") == "mean" ? weighted_mean(s) : 0.0;
  return o;
}

// The samples at the indices `idx` (a bootstrap replicate).
fits::Samples pick(const fits::Samples& s, const std::vector<std::size_t>& idx) {
  fits::Samples r;
  r.source = s.source;
  r.v.reserve(idx.size());
  for (const std::size_t i : idx)
    r.v.push_back(s.v[i]);
  if (!s.w.empty()) {
    r.w.reserve(idx.size());
    for (const std::size_t i : idx)
      r.w.push_back(s.w[i]);
  }
  return r;
}

// i.i.d. bootstrap of `statistic` over the samples; replicates that throw gb::Error count as failed.
fits::BootstrapSummary bootstrap(const fits::Samples& s, std::size_t resamples,
                                 const std::function<double(const fits::Samples&)>& statistic) {
  fits::Resampler rs(bootstrap_seed);
  std::vector<std::size_t> idx;
  std::vector<double> values(resamples, nan);
  for (auto& value : values) {
    rs.draw(s.v.size(), s.v.size(), idx);
    try {
      value = statistic(pick(s, idx));
    } catch (const Error&) {
      value = nan;
    }
  }
  fits::BootstrapSummary b = fits::summarize(std::move(values), bootstrap_level);
  b.block_length = 1;
  return b;
}

// The bootstrap's SD as the uncertainty; a failed bootstrap is an error, never a silent 0.
double bootstrap_sd(const fits::BootstrapSummary& b, const MetricArgs& args, std::size_t resamples) {
  if (!(b.se > 0.0) || !std::isfinite(b.se)) {
    throw NumericalError(
        fmt::format("{}: the bootstrap gave no spread ({} of {} resamples failed, SD {}): "
                    "no uncertainty",
                    args.target().label(), b.failed, resamples, b.se));
  }
  return b.se;
}

std::string bootstrap_words(const fits::BootstrapSummary& b, std::size_t resamples, std::string_view of) {
  return fmt::format("SD of an i.i.d. bootstrap of {} ({} resamples, {} failed, seed {})", of, resamples,
                     b.failed, bootstrap_seed);
}

void add_common_details(MetricValue& m, const Input& in) {
  m.details["time_used"] = in.time_used;
  m.details["n_samples"] = static_cast<double>(in.s.v.size());
  m.details["n_eff"] = in.n_eff;
}

// ---- tail_alpha, tail_aic_exponential_minus_gaussian, tail_kurtosis ----

MetricValue tail_alpha(const RunData& run, const MetricArgs& args) {
  const Input in = read_samples(run, args);
  fits::TailOptions o = tail_options(args, in.s);
  o.bootstrap.resamples = resamples_of(args, true);
  o.bootstrap.seed = bootstrap_seed;
  o.bootstrap.level = bootstrap_level;
  const fits::TailFit f = fits::fit_tail(in.s, o);
  if (!(f.alpha.total > 0.0) || !std::isfinite(f.alpha.total)) {
    throw NumericalError(fmt::format("{}: the tail fit gave alpha = {} with no finite error ({})",
                                     args.target().label(), f.alpha.value, f.errors.sentence()));
  }
  MetricValue m;
  m.value = f.alpha.value;
  m.uncertainty = f.alpha.total;
  m.uncertainty_method =
      "maximum-likelihood stretched-exponential fit (fits::fit_tail); " + f.errors.sentence();
  add_common_details(m, in);
  m.details["v_min"] = o.v_min;
  m.details["center"] = o.center;
  m.details["n_tail"] = static_cast<double>(f.n_points);
  m.details["alpha_stat"] = f.alpha.stat;
  m.details["alpha_sys"] = f.alpha.sys;
  m.details["alpha_fisher"] = f.alpha_fit_err;
  m.details["v_c"] = f.v_c.value;
  m.details["aic_exponential_minus_gaussian"] = f.aic_exponential - f.aic_gaussian;
  m.details["kurtosis"] = f.kurtosis;
  return m;
}

// AIC(exponential) - AIC(Gaussian) = 2 (ln L_G - ln L_E): both have k = 1, so the difference is twice the
// log-likelihood ratio of the two one-parameter tails of fits::fit_tail. With u = |v - center| > v_min (and
// v_max = inf) their log-densities are (fits/tail.hpp with alpha = 1, 2; Q(1/2, x^2) = erfc x):
//   ln p_E(u) = -(u - v_min)/v_E - ln(2 v_E),
//   ln p_G(u) = -(u/v_G)^2 - ln(sqrt(pi) v_G erfc(v_min/v_G)).
// The difference is a sum over the tail samples of d_i = 2 w_i (ln p_G - ln p_E)(u_i), so its spread is that
// of a sum: the bootstrap resamples the d_i at the fitted scales, and Vuong's SD 2 sqrt(sum w^2 Var_w(ln p_G
// - ln p_E)) (Econometrica 57, 307 (1989); sum w^2 = n unweighted) is reported beside it. Refitting v_E, v_G
// per resample would change the difference only at O(1) (each scale maximises its own likelihood), against an
// SD of O(sqrt(n)).
MetricValue tail_aic(const RunData& run, const MetricArgs& args) {
  const Input in = read_samples(run, args);
  fits::TailOptions o = tail_options(args, in.s);
  o.window_shift = 0.0;
  const std::size_t B = resamples_of(args, false);
  const fits::TailFit f = fits::fit_tail(in.s, o);
  const double vE = f.v_c_exponential, vG = f.v_c_gaussian;
  if (!std::isfinite(f.aic_exponential - f.aic_gaussian) || !(vE > 0.0) || !(vG > 0.0)) {
    throw NumericalError(
        fmt::format("{}: a one-parameter tail fit did not converge (v_c = {} exponential, {} "
                    "Gaussian)",
                    args.target().label(), vE, vG));
  }
  const double ln_norm_G = std::log(std::sqrt(std::numbers::pi) * vG * std::erfc(o.v_min / vG));
  fits::Samples d;  // the tail's pointwise terms 2 w (ln p_G - ln p_E)
  double sum_w = 0.0, sum_w2 = 0.0, mean = 0.0, m2 = 0.0;
  for (std::size_t i = 0; i < in.s.v.size(); ++i) {
    const double u = std::abs(in.s.v[i] - o.center);
    if (!(u > o.v_min)) continue;
    const double w = in.s.w.empty() ? 1.0 : in.s.w[i];
    const double r = (-(u / vG) * (u / vG) - ln_norm_G) - (-(u - o.v_min) / vE - std::log(2.0 * vE));
    d.v.push_back(2.0 * w * r);
    // Welford's weighted mean and variance of r.
    sum_w += w;
    sum_w2 += w * w;
    const double delta = r - mean;
    mean += w / sum_w * delta;
    m2 += w * delta * (r - mean);
  }
  const auto b =
      bootstrap(d, B, [](const fits::Samples& r) { return std::accumulate(r.v.begin(), r.v.end(), 0.0); });
  MetricValue m;
  m.value = f.aic_exponential - f.aic_gaussian;
  m.uncertainty = bootstrap_sd(b, args, B);
  m.uncertainty_method = bootstrap_words(
      b, B, "the tail samples' log-likelihood ratios at the fitted scales (Vuong's SD in details)");
  add_common_details(m, in);
  m.details["v_min"] = o.v_min;
  m.details["center"] = o.center;
  m.details["n_tail"] = static_cast<double>(f.n_points);
  m.details["v_c_exponential"] = vE;
  m.details["v_c_gaussian"] = vG;
  m.details["pointwise_sum"] = std::accumulate(d.v.begin(), d.v.end(), 0.0);
  m.details["vuong_sd"] = 2.0 * std::sqrt(sum_w2 * m2 / sum_w);
  m.details["bootstrap_mean"] = b.mean;
  return m;
}

MetricValue tail_kurtosis(const RunData& run, const MetricArgs& args) {
  const Input in = read_samples(run, args);
  const std::size_t B = resamples_of(args, false);
  const double k = fits::kurtosis(in.s);
  const auto b = bootstrap(in.s, B, [](const fits::Samples& r) { return fits::kurtosis(r); });
  MetricValue m;
  m.value = k;
  m.uncertainty = bootstrap_sd(b, args, B);
  m.uncertainty_method = bootstrap_words(b, B, "the samples");
  add_common_details(m, in);
  m.details["bootstrap_mean"] = b.mean;
  m.details["bootstrap_lo"] = b.lo;
  m.details["bootstrap_hi"] = b.hi;
  return m;
}

// ---- ks_velocity ----

// A weighted sample sorted by value, for ECDFs.
struct Sorted {
  std::vector<double> v, w;
};

Sorted sorted_of(const fits::Samples& s) {
  std::vector<std::size_t> order(s.v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.v[a] < s.v[b]; });
  Sorted r;
  for (const std::size_t i : order) {
    r.v.push_back(s.v[i]);
    r.w.push_back(s.w.empty() ? 1.0 : s.w[i]);
  }
  return r;
}

// D = sup_v |F_a(v) - F_b(v)| of the weighted ECDFs F(v) = sum_{v_i <= v} w_i c_i / sum w_i c_i, c the
// multiplicities (1, or the counts of a bootstrap replicate). The sup is reached at a sample value, after
// all samples tied at it are counted.
double ks_distance(const Sorted& a, const std::vector<double>& ca, const Sorted& b,
                   const std::vector<double>& cb) {
  double Wa = 0.0, Wb = 0.0;
  for (std::size_t i = 0; i < a.v.size(); ++i)
    Wa += a.w[i] * ca[i];
  for (std::size_t j = 0; j < b.v.size(); ++j)
    Wb += b.w[j] * cb[j];
  if (!(Wa > 0.0) || !(Wb > 0.0)) return nan;
  double Fa = 0.0, Fb = 0.0, D = 0.0;
  std::size_t i = 0, j = 0;
  while (i < a.v.size() || j < b.v.size()) {
    const double x = j == b.v.size() || (i < a.v.size() && a.v[i] <= b.v[j]) ? a.v[i] : b.v[j];
    for (; i < a.v.size() && a.v[i] == x; ++i)
      Fa += a.w[i] * ca[i];
    for (; j < b.v.size() && b.v[j] == x; ++j)
      Fb += b.w[j] * cb[j];
    D = std::max(D, std::abs(Fa / Wa - Fb / Wb));
  }
  return D;
}

// Asymptotic p-value of the two-sample test: Q_KS(lambda) with lambda = (sqrt(n) + 0.12 + 0.11/sqrt(n)) D,
// n = n1 n2 / (n1 + n2) (Stephens, J. R. Stat. Soc. B 32, 115 (1970); Numerical Recipes 3rd ed., 14.3.3).
// Q_KS(l) = 2 sum_{j>=1} (-1)^{j-1} exp(-2 j^2 l^2), or for small l the equivalent (Jacobi theta) form
// 1 - sqrt(2 pi)/l sum_{j>=1} exp(-(2j-1)^2 pi^2 / (8 l^2)), which converges fast there.
double ks_p_value(double D, double n) {
  const double sn = std::sqrt(n);
  const double l = (sn + 0.12 + 0.11 / sn) * D;
  if (!(l > 0.0)) return 1.0;
  if (l < 1.18) {
    const double y = std::exp(-std::numbers::pi * std::numbers::pi / (8.0 * l * l));
    double sum = 0.0;
    for (int j = 1; j <= 6; ++j)
      sum += std::pow(y, (2 * j - 1) * (2 * j - 1));
    return std::clamp(1.0 - std::sqrt(2.0 * std::numbers::pi) / l * sum, 0.0, 1.0);
  }
  double sum = 0.0;
  for (int j = 1; j <= 100; ++j) {
    const double term = std::exp(-2.0 * j * j * l * l);
    sum += (j % 2 == 1 ? 2.0 : -2.0) * term;
    if (term < 1e-17) break;
  }
  return std::clamp(sum, 0.0, 1.0);
}

// The reference sample of `against = "reference"`: a CSV with header v or v,weight (also v,w, as
// `granbench fit` reads), '#' comment lines.
fits::Samples read_reference(const MetricArgs& args) {
  const std::string path = args.text("reference");
  const std::string label = args.target().label();
  if (path.empty()) {
    throw InputError(
        fmt::format("{}: against = \"reference\" needs reference = \"FILE.csv\" (v or v,weight)", label));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: reference = \"{}\": cannot read the file", label, path));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  // The header `v,weight` becomes fits' `v,w` in place, so that line numbers stay those of the file.
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t nl = std::min(text.find('\n', pos), text.size());
    const std::string_view line = core::trim(std::string_view(text).substr(pos, nl - pos));
    if (!line.empty() && line.front() != '#') {
      if (core::split_fields(line, ',') == std::vector<std::string_view>{"v", "weight"}) {
        text.replace(pos, nl - pos, "v,w");
      }
      break;
    }
    pos = nl + 1;
  }
  try {
    return fits::parse_samples_csv(text, path);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: reference: {}", label, e.what()));
  }
}

MetricValue ks_velocity(const RunData& run, const MetricArgs& args) {
  const std::string label = args.target().label();
  const std::string against = args.text("against");
  const std::string reference = args.text("reference");
  if (against == core::to_string(args.source())) {
    throw InputError(
        fmt::format("{}: against = \"{}\": the target's own source; expected the other source or "
                    "\"reference\"",
                    label, against));
  }
  if (against != "reference" && !reference.empty()) {
    throw InputError(
        fmt::format("{}: reference = \"{}\" is read only with against = \"reference\" (against = "
                    "\"{}\")",
                    label, reference, against));
  }
  const std::size_t B = resamples_of(args, false);
  const Input in = read_samples(run, args);
  Input other;
  if (against == "reference" && std::filesystem::is_directory(reference)) {
    // Another run folder: its samples from the same source at the same time since its own impact.
    other = read_samples(load_run(reference), args, reference_target(args).source);
  } else if (against == "reference") {
    other.s = read_reference(args);
    rescale_weights(other.s, other.n_eff);
  } else {
    other =
        read_samples(run, args, against == "piv" ? core::TargetSource::piv : core::TargetSource::simulation);
  }
  const Sorted a = sorted_of(in.s), b = sorted_of(other.s);
  const std::vector<double> ones_a(a.v.size(), 1.0), ones_b(b.v.size(), 1.0);
  const double D = ks_distance(a, ones_a, b, ones_b);

  // Bootstrap: both samples resampled independently (i.i.d., with their weights); multiplicities of the
  // sorted samples stand for the replicates, so nothing is re-sorted.
  fits::Resampler rs(bootstrap_seed);
  std::vector<std::size_t> idx;
  std::vector<double> ca(a.v.size()), cb(b.v.size()), reps(B, nan);
  for (auto& rep : reps) {
    std::fill(ca.begin(), ca.end(), 0.0);
    std::fill(cb.begin(), cb.end(), 0.0);
    rs.draw(a.v.size(), a.v.size(), idx);
    for (const std::size_t i : idx)
      ca[i] += 1.0;
    rs.draw(b.v.size(), b.v.size(), idx);
    for (const std::size_t j : idx)
      cb[j] += 1.0;
    rep = ks_distance(a, ca, b, cb);
  }
  fits::BootstrapSummary bs = fits::summarize(std::move(reps), bootstrap_level);
  bs.block_length = 1;

  MetricValue m;
  m.value = D;
  m.uncertainty = bootstrap_sd(bs, args, B);
  m.uncertainty_method = bootstrap_words(bs, B, "both samples") +
                         "; D >= 0 is biased up by about 0.87/sqrt(n) when the "
                         "distributions agree (n = n1 n2 / (n1 + n2), effective sizes)";
  m.details["time_used"] = in.time_used;
  if (against != "reference") m.details["time_used_other"] = other.time_used;
  m.details["n_samples"] = static_cast<double>(in.s.v.size());
  m.details["n_samples_other"] = static_cast<double>(other.s.v.size());
  m.details["n_eff"] = in.n_eff;
  m.details["n_eff_other"] = other.n_eff;
  const double n = in.n_eff * other.n_eff / (in.n_eff + other.n_eff);
  m.details["n_eff_combined"] = n;
  m.details["p_value"] = ks_p_value(D, n);
  m.details["bootstrap_mean"] = bs.mean;
  return m;
}

}  // namespace

std::vector<MetricInfo> velocity_metrics() {
  const auto info = [](std::string name, std::string summary, std::vector<KeySpec> keys,
                       MetricValue (*evaluate)(const RunData&, const MetricArgs&)) {
    MetricInfo m;
    m.name = std::move(name);
    m.summary = std::move(summary);
    m.sources = both_sources;
    m.reads_scene = true;
    m.reads_pairs = false;
    m.value_is_time = false;
    m.keys = std::move(keys);
    m.evaluate = evaluate;
    return m;
  };
  std::vector<MetricInfo> all;
  all.push_back(
      info("tail_alpha",
           "stretched exponent alpha of the velocity tail P(v) ∝ exp(-(|v - c|/v_c)^alpha) (1: "
           "exponential, 2: Gaussian)",
           {time_key(), component_key(), v_min_key(), center_key(),
            bootstrap_key("i.i.d. bootstrap resamples of the tail for alpha's stat error (seed 1); 0: "
                          "the inverse Fisher information")},
           tail_alpha));
  all.push_back(info("tail_kurtosis",
                     "kurtosis m4/m2^2 of one velocity component (3: Gaussian, 6: exponential)",
                     {time_key(), component_key(),
                      bootstrap_key("i.i.d. bootstrap resamples for the uncertainty (seed 1), >= 20")},
                     tail_kurtosis));
  all.push_back(
      info("tail_aic_exponential_minus_gaussian",
           "AIC(exponential) - AIC(Gaussian) of the velocity tail (< 0: the exponential fits better)",
           {time_key(), component_key(), v_min_key(), center_key(),
            bootstrap_key("i.i.d. bootstrap resamples of the tail for the uncertainty (seed 1), >= 20")},
           tail_aic));
  all.push_back(
      info("ks_velocity",
           "two-sample Kolmogorov-Smirnov distance sup|F1 - F2| of one velocity component against the "
           "other source or a reference sample",
           {time_key(), component_key(), against_key(), reference_key(), reference_side_key(),
            reference_source_key(),
            bootstrap_key("i.i.d. bootstrap resamples of both samples for the uncertainty (seed 1), >= 20")},
           ks_velocity));
  return all;
}

}  // namespace gb::compare
