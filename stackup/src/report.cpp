#include "gerosim/stackup/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/readable.hpp"
#include "gerosim/plot/svg.hpp"

namespace gerosim::stackup {

namespace {

using json = nlohmann::json;

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json number(std::optional<double> v) { return v ? number(*v) : json(nullptr); }

std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : ""; }

std::string csv_text(const std::string& text) {
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return out + "\"";
}

const char* method_name(SamplingMethod m) {
  switch (m) {
    case SamplingMethod::monte_carlo: return "monte_carlo";
    case SamplingMethod::latin_hypercube: return "latin_hypercube";
    case SamplingMethod::one_at_a_time: return "one_at_a_time";
  }
  return "?";
}

std::vector<double> output_values(const std::vector<SampleOutcome>& outcomes, std::size_t column) {
  std::vector<double> v;
  for (const SampleOutcome& o : outcomes) v.push_back(o.status == SampleStatus::ok ? o.outputs.at(column) : std::nan(""));
  return v;
}

std::vector<double> input_values(const std::vector<SampleOutcome>& outcomes, std::size_t parameter) {
  std::vector<double> v;
  for (const SampleOutcome& o : outcomes) v.push_back(o.status == SampleStatus::ok ? o.inputs.at(parameter) : std::nan(""));
  return v;
}

// What a reader sees instead of a column key: "delivery_flow_lpm@1000rpm_10bar" is
// "delivery flow [L/min] at 1000 rpm, 10 bar", "inner_profile_offset_mm" "inner profile offset [mm]".
std::string display_name(const std::string& key) {
  const std::size_t at = key.find('@');
  std::string text = readable_key(key.substr(0, at));
  if (at != std::string::npos) {  // the point: "1000rpm_10bar" or "1000rpm_orifice1.8mm2"
    std::string point = key.substr(at + 1);
    std::string pretty;
    for (std::size_t i = 0; i < point.size(); ++i) {
      const char ch = point[i];
      if (ch == '_') pretty += ", ";
      else if (std::isalpha(static_cast<unsigned char>(ch)) && i > 0 && std::isdigit(static_cast<unsigned char>(point[i - 1])))
        pretty += std::string(" ") + ch;
      else pretty += ch;
    }
    for (auto [from, to] : {std::pair{"mm2", "mm²"}, std::pair{"orifice", "orifice "}})
      for (std::size_t k = pretty.find(from); k != std::string::npos; k = pretty.find(from, k + std::strlen(to)))
        pretty.replace(k, std::strlen(from), to);
    text += " at " + pretty;
  }
  return text;
}

// Tolerances of a few µm read better in µm than as 0.004 mm: values and their axis label.
void scale_small_millimetres(std::vector<double>& values, std::string& label) {
  const std::string mm = "[mm]";
  if (label.size() < mm.size() || label.compare(label.size() - mm.size(), mm.size(), mm) != 0) return;
  double largest = 0;
  for (double v : values)
    if (std::isfinite(v)) largest = std::max(largest, std::abs(v));
  if (largest == 0 || largest >= 0.1) return;
  for (double& v : values) v *= 1000;
  label.replace(label.size() - mm.size(), mm.size(), "[µm]");
}

plot::LineChart histogram(const OutputStatistics& s, const std::vector<double>& values) {
  std::string capability;
  if (s.lower || s.upper)
    capability = fmt::format(", {:.1f} % out of spec{}", 100 * s.out_of_spec_fraction, s.cpk ? fmt::format(", Cpk {:.2f}", *s.cpk) : "");
  plot::LineChart chart{fmt::format("{}: mean {:.4g}, sd {:.3g}, n = {}{}", display_name(s.name), s.mean, s.sd, s.count, capability),
                        display_name(s.name), "samples", {}};
  chart.y_from_zero = true;  // counts: the bars stand on the frame
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  if (v.empty()) return chart;
  const int bins = std::clamp(static_cast<int>(std::ceil(std::sqrt(static_cast<double>(v.size())))), 5, 40);
  double lo = s.min, hi = s.max;
  if (hi - lo <= 1e-12 * std::max(1.0, std::abs(hi))) lo -= 0.5 * std::max(1e-9, std::abs(lo) * 1e-3), hi = 2 * s.max - lo;
  std::vector<int> counts(static_cast<std::size_t>(bins), 0);
  for (double x : v) ++counts[static_cast<std::size_t>(std::clamp(static_cast<int>((x - lo) / (hi - lo) * bins), 0, bins - 1))];
  plot::Series bars{"", {}, {}, plot::palette(0), false, true};
  for (int b = 0; b < bins; ++b) {
    const double x0 = lo + (hi - lo) * b / bins, x1 = lo + (hi - lo) * (b + 1) / bins;
    bars.x.insert(bars.x.end(), {x0, x0, x1, x1});
    bars.y.insert(bars.y.end(), {0.0, double(counts[static_cast<std::size_t>(b)]), double(counts[static_cast<std::size_t>(b)]), 0.0});
  }
  // A bin's width of margin on both sides, so that the outer bars do not sit on the frame.
  const double margin = (hi - lo) / bins;
  bars.x.insert(bars.x.begin(), lo - margin), bars.y.insert(bars.y.begin(), 0.0);
  bars.x.push_back(hi + margin), bars.y.push_back(0.0);
  chart.series.push_back(bars);
  const double top = 1.08 * *std::max_element(counts.begin(), counts.end());  // headroom above the tallest bar
  auto vertical = [&](const char* label, double x, const char* colour) {
    chart.series.push_back({fmt::format("{} {:.4g}", label, x), {x, x}, {0, top}, colour, true});
  };
  vertical("mean", s.mean, "#333");
  if (s.lower) vertical("lower spec", *s.lower, plot::palette(1));
  if (s.upper) vertical("upper spec", *s.upper, plot::palette(1));
  return chart;
}

}  // namespace

StudySummary summarise(const Study& study, const std::vector<SampleOutcome>& outcomes) {
  StudySummary summary;
  summary.samples = static_cast<int>(outcomes.size());
  for (const SampleOutcome& o : outcomes) {
    summary.ok += o.status == SampleStatus::ok;
    summary.invalid_geometry += o.status == SampleStatus::invalid_geometry;
    summary.failed += o.status == SampleStatus::failed;
  }
  const std::vector<std::string> columns = study.output_columns();
  const std::vector<const OutputSpec*> specs = study.output_column_specs();
  for (std::size_t c = 0; c < columns.size(); ++c)
    summary.outputs.push_back(describe(columns[c], output_values(outcomes, c), specs[c]->lower, specs[c]->upper));

  std::vector<std::vector<double>> x;
  for (std::size_t j = 0; j < study.parameters.size(); ++j) x.push_back(input_values(outcomes, j));
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const std::vector<double> y = output_values(outcomes, c);
    summary.r_squared.push_back(std::nan(""));
    if (study.method == SamplingMethod::one_at_a_time) {
      for (std::size_t j = 0; j < study.parameters.size(); ++j) {
        Sensitivity s{study.parameters[j].name, columns[c]};
        auto at = [&](int index) {
          for (const SampleOutcome& o : outcomes)
            if (o.index == index && o.status == SampleStatus::ok) return o.outputs[c];
          return std::nan("");
        };
        s.low = at(1 + 2 * static_cast<int>(j)), s.high = at(2 + 2 * static_cast<int>(j));
        s.swing = s.high - s.low;
        s.rank_correlation = s.src = std::nan("");
        summary.sensitivities.push_back(s);
      }
    } else {
      const std::vector<double> src = standardised_regression(x, y, &summary.r_squared.back());
      for (std::size_t j = 0; j < study.parameters.size(); ++j) {
        Sensitivity s{study.parameters[j].name, columns[c]};
        s.rank_correlation = rank_correlation(x[j], y);
        s.src = src[j];
        s.low = s.high = s.swing = std::nan("");
        summary.sensitivities.push_back(s);
      }
    }
  }
  return summary;
}

namespace {

json study_json(const Study& study) {
  return {{"name", study.name},         {"study_sha256", study.sha256}, {"method", method_name(study.method)},
          {"seed", study.seed},         {"samples", study.samples},     {"angle_steps", study.angle_steps}};
}

// results.csv and results.json: every sample's inputs, outputs, status and reason; the names
// carry their units.
void write_results(const std::filesystem::path& folder, const Study& study, const std::vector<SampleOutcome>& outcomes,
                   const std::vector<std::string>& columns) {
  std::ostringstream csv;
  csv << "sample,status";
  for (const Parameter& p : study.parameters) csv << "," << p.name;
  for (const std::string& c : columns) csv << "," << c;
  csv << ",reason\n";
  json rows = json::array();
  for (const SampleOutcome& o : outcomes) {
    csv << o.index << "," << to_string(o.status);
    json inputs = json::object(), outputs = json::object();
    for (std::size_t j = 0; j < study.parameters.size(); ++j) {
      csv << "," << csv_number(o.inputs.at(j));
      inputs[study.parameters[j].name] = number(o.inputs[j]);
    }
    for (std::size_t c = 0; c < columns.size(); ++c) {
      csv << "," << csv_number(o.outputs.at(c));
      outputs[columns[c]] = number(o.outputs[c]);
    }
    csv << "," << (o.reason.empty() ? "" : csv_text(o.reason)) << "\n";
    rows.push_back({{"sample", o.index}, {"status", to_string(o.status)}, {"inputs", inputs}, {"outputs", outputs},
                    {"reason", o.reason}});
  }
  write_file_atomically(folder / "results.csv", csv.str());
  write_file_atomically(folder / "results.json", json({{"study", study_json(study)}, {"samples", rows}}).dump(1) + "\n");
}

// summary.json: counts, each output's statistics against its spec, the sensitivities.
void write_summary(const std::filesystem::path& folder, const Study& study, const StudySummary& summary) {
  json stats = json::array(), sens = json::array();
  for (std::size_t c = 0; c < summary.outputs.size(); ++c) {
    const OutputStatistics& s = summary.outputs[c];
    stats.push_back({{"output", s.name}, {"regression_r_squared", number(summary.r_squared[c])}, {"count", s.count}, {"mean", number(s.mean)}, {"sd", number(s.sd)},
                     {"min", number(s.min)}, {"max", number(s.max)}, {"p01", number(s.p01)}, {"p05", number(s.p05)},
                     {"p50", number(s.p50)}, {"p95", number(s.p95)}, {"p99", number(s.p99)},
                     {"lower_spec", number(s.lower)}, {"upper_spec", number(s.upper)},
                     {"out_of_spec_fraction", number(s.out_of_spec_fraction)}, {"cpk", number(s.cpk)}});
  }
  for (const Sensitivity& s : summary.sensitivities) {
    json j = {{"parameter", s.parameter}, {"output", s.output}};
    if (study.method == SamplingMethod::one_at_a_time)
      j["output_at_low"] = number(s.low), j["output_at_high"] = number(s.high), j["swing"] = number(s.swing);
    else
      j["rank_correlation"] = number(s.rank_correlation), j["src"] = number(s.src);
    sens.push_back(j);
  }
  const json summary_json = {{"study", study_json(study)},
                             {"counts", {{"samples", summary.samples}, {"ok", summary.ok},
                                         {"invalid_geometry", summary.invalid_geometry}, {"failed", summary.failed}}},
                             {"outputs", stats},
                             {"sensitivities", sens}};
  write_file_atomically(folder / "summary.json", summary_json.dump(2) + "\n");
}

// A tornado chart of one output: its sensitivities, largest first; `order` receives the
// parameters in that order.
plot::BarChart tornado_of(const Study& study, const StudySummary& summary, std::size_t c, const std::string& column,
                          std::vector<std::pair<double, std::size_t>>& order) {
  const std::size_t p = study.parameters.size();
  const std::string fit = std::isfinite(summary.r_squared[c]) ? fmt::format(" (linear model R² = {:.3f})", summary.r_squared[c]) : "";
  plot::BarChart tornado{display_name(column) + fit, study.method == SamplingMethod::one_at_a_time
                                                         ? "output at high minus output at low limit"
                                                         : "standardised regression coefficient [-]", {}, {}};
  for (std::size_t j = 0; j < p; ++j) {
    const Sensitivity& s = summary.sensitivities[c * p + j];
    const double v = study.method == SamplingMethod::one_at_a_time ? s.swing : s.src;
    order.push_back({std::isfinite(v) ? std::abs(v) : -1.0, j});
  }
  std::stable_sort(order.begin(), order.end(), [](auto a, auto b) { return a.first > b.first; });
  for (auto [magnitude, j] : order) {
    const Sensitivity& s = summary.sensitivities[c * p + j];
    tornado.labels.push_back(display_name(s.parameter));
    tornado.values.push_back(study.method == SamplingMethod::one_at_a_time ? s.swing : s.src);
  }
  return tornado;
}

// A histogram per output, a tornado chart per output, and each output against the parameter it
// is most sensitive to.
void write_study_plots(const std::filesystem::path& folder, const Study& study, const std::vector<SampleOutcome>& outcomes,
                       const StudySummary& summary, const std::vector<std::string>& columns) {
  std::vector<plot::LineChart> histograms, scatters;
  std::vector<plot::BarChart> tornados;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const std::vector<double> y = output_values(outcomes, c);
    histograms.push_back(histogram(summary.outputs[c], y));
    std::vector<std::pair<double, std::size_t>> order;
    tornados.push_back(tornado_of(study, summary, c, columns[c], order));
    if (!order.empty()) {
      const std::size_t j = order.front().second;
      std::vector<double> x = input_values(outcomes, j);
      std::string x_name = display_name(study.parameters[j].name);
      scale_small_millimetres(x, x_name);
      plot::Series dots{"", x, y, plot::palette(0)};
      dots.markers = true;
      scatters.push_back({fmt::format("{} against {}", display_name(columns[c]), x_name), x_name, display_name(columns[c]), {dots}});
    }
  }
  const int grid = columns.size() > 1 ? 2 : 1;
  const std::string what = fmt::format("{} ({} samples, {})", study.name, study.samples, method_name(study.method));
  write_file_atomically(folder / "histograms.svg", plot::render_svg(histograms, grid, 620, 340, what + ": outputs"));
  write_file_atomically(folder / "tornado.svg", plot::render_svg(tornados, grid, 560, 320, what + ": sensitivities"));
  write_file_atomically(folder / "scatter.svg", plot::render_svg(scatters, grid, 620, 340, what + ": each output against its strongest parameter"));
}

}  // namespace

void write_study_outputs(const std::filesystem::path& folder, const Study& study, const std::vector<SampleOutcome>& outcomes) {
  const std::vector<std::string> columns = study.output_columns();
  const StudySummary summary = summarise(study, outcomes);
  write_results(folder, study, outcomes, columns);
  write_summary(folder, study, summary);
  write_study_plots(folder, study, outcomes, summary, columns);
}

}  // namespace gerosim::stackup
