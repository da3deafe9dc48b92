#include "experiments/sweep/figures.hpp"

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "engine/io/child_process.hpp"
#include "engine/gnuplot_text.hpp"
#include "engine/json_input.hpp"
#include "engine/io/output_path.hpp"
#include "experiments/sweep/records.hpp"

namespace experiments {

namespace {

// Whether the group's learner varies along axis x: every learner along rho and K, learners with
// slots along M, with nodes along Q, and along an extra axis the learners that read it.
bool varies_along(const GroupKey& g, const std::string& x) {
  if (x == "rho" || x == "K") return true;
  if (x == "M") return is_isem(g.algorithm);
  if (x == "Q") return has_nodes(g.algorithm);
  return find_axis(g.axes, x) != nullptr;
}

double axis_value(const GroupKey& g, const std::string& x) {
  if (x == "K") return g.K;
  if (x == "M") return g.M;
  if (x == "Q") return g.Q;
  if (x == "rho") return g.rho;
  const AxisValue* v = find_axis(g.axes, x);
  return v ? v->value : 0.0;
}

std::string axis_label(const std::string& x) {
  if (x == "K") return "training episodes K";
  if (x == "M") return "iSEM threads M";
  if (x == "Q") return "controller nodes |Q_n|";
  if (x == "rho") return "expert share rho";
  return x;  // an extra axis: the field's name
}

bool log_axis(const std::string& x) { return x == "K" || x == "M"; }

// Every string of a script is a single-quoted literal: gnuplot runs nothing from it.
std::string quote(const std::string& s) { return engine::gnuplot_string(s); }

}  // namespace

std::vector<SummaryRow> figure_rows(const std::vector<SummaryRow>& rows, const FigureSpec& spec) {
  std::vector<SummaryRow> out;
  for (const auto& r : rows) {
    const auto& g = r.group;
    if (spec.rho && g.rho != *spec.rho) continue;
    if (spec.K && g.K != *spec.K) continue;
    // The baseline has neither nodes nor slots: it stands in every Q and M.
    if (spec.Q && has_nodes(g.algorithm) && g.Q != *spec.Q) continue;
    if (spec.M && is_isem(g.algorithm) && g.M != *spec.M) continue;
    // Likewise a learner that does not read an extra axis stands in each of its values.
    bool match = true;
    for (const AxisValue& w : spec.where_axes)
      if (const AxisValue* v = find_axis(g.axes, w.name)) match = match && v->value == w.value;
    if (!match) continue;
    out.push_back(r);
  }
  return out;
}

namespace {

// What a figure plots: series -> x -> (mean, sd), and learners that do not vary along x as
// constant lines (PoEM against M, the baseline against M and Q).
struct FigureSeries {
  std::map<std::string, std::map<double, std::pair<double, double>>> points;
  std::map<std::string, double> flat;
  double xmin = 1e300, xmax = -1e300;
};

FigureSeries collect_series(const std::vector<SummaryRow>& rows, const std::string& x, const std::string& metric) {
  // Which dimensions other than x vary: they name the series.
  std::set<double> rhos;
  std::set<int> Ks, Ms, Qs;
  std::map<std::string, std::set<double>> extra;  // extra axes' values
  for (const auto& r : rows) {
    rhos.insert(r.group.rho);
    Ks.insert(r.group.K);
    if (has_nodes(r.group.algorithm)) Qs.insert(r.group.Q);
    if (is_isem(r.group.algorithm)) Ms.insert(r.group.M);
    for (const AxisValue& v : r.group.axes) extra[v.name].insert(v.value);
  }
  auto series_name = [&](const GroupKey& g) {
    std::ostringstream s;
    s << learner_label(g.algorithm);
    if (x != "rho" && rhos.size() > 1) s << " rho=" << g.rho;
    if (x != "K" && Ks.size() > 1) s << " K=" << g.K;
    if (x != "Q" && has_nodes(g.algorithm) && Qs.size() > 1) s << " Q=" << g.Q;
    if (x != "M" && is_isem(g.algorithm) && Ms.size() > 1) s << " M=" << g.M;
    for (const AxisValue& v : g.axes)
      if (x != v.name && extra.at(v.name).size() > 1) s << " " << v.name << "=" << engine::format_number(v.value);
    return s.str();
  };
  // Every learner's simulated episodes beside its name (0 for batch learners): the cost of its
  // value. A series spans its x values, so it shows their range.
  std::map<std::string, std::pair<double, double>> simulated;
  for (const auto& r : rows) {
    const auto it = r.metrics.find("simulated_episodes");
    const double v = it == r.metrics.end() || it->second.n == 0 ? 0.0 : it->second.mean;
    auto [at, fresh] = simulated.try_emplace(series_name(r.group), v, v);
    if (!fresh) at->second = {std::min(at->second.first, v), std::max(at->second.second, v)};
  }
  auto with_cost = [&](const std::string& name) {
    const auto [lo, hi] = simulated.at(name);
    std::ostringstream s;
    s << name << " [simulated episodes " << std::setprecision(6) << lo;
    if (hi > lo) s << "-" << hi;
    s << "]";
    return s.str();
  };
  FigureSeries out;
  for (const auto& r : rows) {
    const auto it = r.metrics.find(metric);
    if (it == r.metrics.end()) throw std::invalid_argument("draw_figure: unknown metric " + metric);
    if (it->second.n == 0) continue;  // undefined for every repetition
    const bool constant = !varies_along(r.group, x);
    const std::string name = with_cost(series_name(r.group));
    if (constant) {
      out.flat[name + (x == "M" && r.group.algorithm == algorithm_named("poem") ? " (M = 1)" : "")] = it->second.mean;
      continue;
    }
    out.points[name][axis_value(r.group, x)] = {it->second.mean, it->second.sd};
  }
  for (const auto& [name, points] : out.points)
    for (const auto& [xv, ms] : points) {
      out.xmin = std::min(out.xmin, xv);
      out.xmax = std::max(out.xmax, xv);
    }
  return out;
}

std::string y_label(const std::string& metric) {
  return metric == "test_value"       ? "test (hold-out) value, eq. 1"
         : metric == "onpolicy_value" ? "on-policy value (mean discounted return)"
         : metric == "test_wis"       ? "test value, WIS"
         : metric == "test_wpdis"     ? "test value, WPDIS"
         : metric == "test_clipped"   ? "test value, clipped IS"
                                      : metric;
}

// The plot clauses: one error-bar line per series (shifted a little along x so that their error
// bars do not hide each other), the constant learners, and the reference policies.
std::vector<std::string> plot_clauses(const FigureSeries& series, const std::string& x, const std::string& metric,
                                      const std::string& stem, const std::vector<ReferenceRow>& references) {
  std::vector<std::string> plots;
  const bool log_x = log_axis(x);
  const double span = series.xmax > series.xmin ? series.xmax - series.xmin : 1.0;
  const std::size_t count = series.points.size();
  std::size_t i = 0;
  for (const auto& [name, points] : series.points) {
    const double shift = (static_cast<double>(i) - 0.5 * static_cast<double>(count - 1)) * 0.015;
    std::ostringstream using_x;
    using_x << std::setprecision(6) << (log_x ? "($1*" + std::to_string(1.0 + shift) + ")" : "($1+" + std::to_string(shift * span) + ")");
    plots.push_back(quote(stem + ".dat") + " index " + std::to_string(i) + " using " + using_x.str() +
                    ":2:3 with yerrorlines lw 2 title " + quote(name));
    ++i;
  }
  for (const auto& [name, value] : series.flat)
    plots.push_back(std::to_string(value) + " with lines dt 2 lw 2 title " + quote(name));
  if (metric.rfind("test_", 0) == 0 || metric == "onpolicy_value" || metric == "victims_saved" || metric == "victims_lost") {
    for (const auto& ref : references) {
      const double v = metric == "victims_saved" ? ref.victims_saved.mean
                       : metric == "victims_lost" ? ref.victims_lost.mean
                                                  : ref.onpolicy_value.mean;
      std::ostringstream name;
      name << (ref.policy == "expert" ? "expert" : "behaviour rho=") ;
      if (ref.policy != "expert") name << ref.rho;
      name << " (on-policy)";
      plots.push_back(std::to_string(v) + " with lines dt 3 lw 1 title " + quote(name.str()));
    }
  }
  return plots;
}

std::string figure_script(const FigureSpec& spec, const std::string& metric, const std::string& stem,
                          const FigureSeries& series, const std::vector<ReferenceRow>& references) {
  const std::string& x = spec.x;
  std::ostringstream gp;
  gp << std::setprecision(10);
  gp << "# Regenerate with: gnuplot " << engine::gnuplot_comment(stem) << ".gp (run inside this folder)\n";
  gp << "set title " << quote(spec.title) << " noenhanced\n";
  gp << "set xlabel " << quote(axis_label(x)) << " noenhanced\n";
  gp << "set ylabel " << quote(y_label(metric)) << " noenhanced\n";
  // The legend below the plot, so the data get the whole width.
  gp << "set key below maxrows 4 noenhanced\nset grid\n";
  // gnuplot cycles through 8 colours; Figure 2(b) alone draws 13 lines. 16 distinct ones.
  static const char* const colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                                         "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#000080", "#800000",
                                         "#008080", "#808000", "#ff00ff", "#000000"};
  for (std::size_t i = 0; i < std::size(colours); ++i)
    gp << "set linetype " << i + 1 << " lc rgb '" << colours[i] << "'\n";
  gp << "set linetype cycle 16\n";
  const bool log_x = log_axis(x);
  if (log_x) gp << "set logscale x 2\n";
  if (series.xmin <= series.xmax) {
    const double xmin = series.xmin, xmax = series.xmax;
    const double lo = log_x ? xmin / 1.25 : xmin - 0.05 * (xmax - xmin + 1), hi = log_x ? xmax * 1.25 : xmax + 0.05 * (xmax - xmin + 1);
    gp << "set xrange [" << lo << ":" << hi << "]\n";
  }
  // Ticks at the axis's grid values, and only there (a log axis would label powers of 2).
  std::set<double> grid;
  for (const auto& [name, points] : series.points)
    for (const auto& [xv, ms] : points) grid.insert(xv);
  if (!grid.empty()) {
    gp << "set xtics (";
    for (auto it = grid.begin(); it != grid.end(); ++it) gp << (it == grid.begin() ? "" : ", ") << *it;
    gp << ")\n";
  }
  const std::vector<std::string> plots = plot_clauses(series, x, metric, stem, references);
  if (plots.empty()) throw std::runtime_error("draw_figure: nothing to plot");
  std::string plot_cmd = "plot ";
  for (std::size_t i = 0; i < plots.size(); ++i) plot_cmd += (i ? ", \\\n     " : "") + plots[i];
  gp << "set terminal pngcairo size 1000,700 noenhanced\nset output " << quote(stem + ".png") << "\n" << plot_cmd << "\n";
  gp << "set terminal svg size 1000,700 dynamic noenhanced\nset output " << quote(stem + ".svg") << "\nreplot\nunset output\n";
  return gp.str();
}

}  // namespace

namespace {

std::vector<ReferenceRow> figure_references(const std::vector<ReferenceRow>& all_references, const FigureSpec& spec) {
  std::vector<ReferenceRow> references;
  for (const auto& ref : all_references)
    if (ref.policy == "expert" || !spec.rho || ref.rho == *spec.rho) references.push_back(ref);
  return references;
}

}  // namespace

std::string figure_gnuplot_script(const std::vector<SummaryRow>& all_rows, const std::vector<ReferenceRow>& all_references,
                                  const FigureSpec& spec, const std::string& metric, const std::string& stem) {
  const FigureSeries series = collect_series(figure_rows(all_rows, spec), spec.x, metric);
  return figure_script(spec, metric, stem, series, figure_references(all_references, spec));
}

FigureFiles draw_figure(const std::vector<SummaryRow>& all_rows, const std::vector<ReferenceRow>& all_references,
                        const FigureSpec& spec, const std::string& metric, const std::string& dir,
                        const std::string& stem) {
  const std::vector<SummaryRow> rows = figure_rows(all_rows, spec);
  const std::vector<ReferenceRow> references = figure_references(all_references, spec);
  const FigureSeries series = collect_series(rows, spec.x, metric);

  FigureFiles files{dir + "/" + stem + ".dat", dir + "/" + stem + ".gp", dir + "/" + stem + ".png",
                    dir + "/" + stem + ".svg"};
  std::ostringstream data;
  data << std::setprecision(10);
  for (const auto& [name, points] : series.points) {
    data << "# " << engine::gnuplot_comment(name) << "\n";
    for (const auto& [xv, ms] : points) data << xv << " " << ms.first << " " << ms.second << "\n";
    data << "\n\n";
  }
  write_file_atomically(files.data, data.str());
  write_file_atomically(files.script, figure_script(spec, metric, stem, series, references));
  run_gnuplot(dir, stem);
  return files;
}

bool draw_curve_figure(const std::map<CellKey, CellRecord>& records, const std::vector<ReferenceRow>& references,
                       const std::string& dir, const std::string& stem) {
  // (learner, rho, K, Q) -> iteration -> the repetitions' (episodes, value).
  std::map<GroupKey, std::map<std::size_t, std::vector<std::pair<double, double>>>> curves;
  std::map<std::tuple<double, int, AxisValues>, std::vector<double>> baseline;  // (rho, K, axes) -> on-policy values
  for (const auto& [key, r] : records) {
    if (key.algorithm == algorithm_named("frequency"))
      baseline[{key.rho, key.K, key.axes}].push_back(r.metrics.onpolicy_value);
    for (std::size_t i = 0; i < r.metrics.curve.size(); ++i)
      curves[group_of(key)][i].push_back(
          {static_cast<double>(r.metrics.curve[i].simulated_episodes), r.metrics.curve[i].value});
  }
  if (curves.empty()) return false;
  std::ostringstream data, gp;
  data << std::setprecision(10);
  gp << std::setprecision(10);
  std::vector<std::string> plots;
  std::size_t index = 0;
  for (const auto& [g, iterations] : curves) {
    std::ostringstream name;
    name << learner_label(g.algorithm) << " rho=" << g.rho << " K=" << g.K << " Q=" << g.Q << axes_text(g.axes);
    data << "# " << engine::gnuplot_comment(name.str()) << ": simulated episodes, mean and sd of the validation value over repetitions\n";
    for (const auto& [i, points] : iterations) {
      std::vector<double> xs, ys;
      for (const auto& [xv, yv] : points) {
        xs.push_back(xv);
        ys.push_back(yv);
      }
      const Statistic sx = summarize(xs), sy = summarize(ys);
      data << sx.mean << " " << sy.mean << " " << sy.sd << "\n";
    }
    data << "\n\n";
    plots.push_back(quote(stem + ".dat") + " index " + std::to_string(index++) + " using 1:2:3 with yerrorlines lw 2 title " +
                    quote(name.str()));
  }
  for (const auto& [at, values] : baseline) {
    std::ostringstream name;
    name << "frequency baseline rho=" << std::get<0>(at) << " K=" << std::get<1>(at) << axes_text(std::get<2>(at))
         << " (on-policy)";
    plots.push_back(std::to_string(summarize(values).mean) + " with lines dt 2 lw 2 title " + quote(name.str()));
  }
  for (const auto& ref : references)
    if (ref.policy == "expert")
      plots.push_back(std::to_string(ref.onpolicy_value.mean) + " with lines dt 3 lw 1 title " + quote("expert (on-policy)"));
  gp << "# Regenerate with: gnuplot " << engine::gnuplot_comment(stem) << ".gp (run inside this folder)\n";
  gp << "set title " << quote("learning curves of the learners that simulate") << " noenhanced\n";
  gp << "set xlabel " << quote("simulated episodes") << " noenhanced\n";
  gp << "set ylabel " << quote("value of the current controller (mean return, validation episodes)") << " noenhanced\n";
  gp << "set key below maxrows 4 noenhanced\nset grid\n";
  std::string plot_cmd = "plot ";
  for (std::size_t i = 0; i < plots.size(); ++i) plot_cmd += (i ? ", \\\n     " : "") + plots[i];
  gp << "set terminal pngcairo size 1000,700 noenhanced\nset output " << quote(stem + ".png") << "\n" << plot_cmd << "\n";
  gp << "set terminal svg size 1000,700 dynamic noenhanced\nset output " << quote(stem + ".svg") << "\nreplot\nunset output\n";
  write_file_atomically(dir + "/" + stem + ".dat", data.str());
  write_file_atomically(dir + "/" + stem + ".gp", gp.str());
  run_gnuplot(dir, stem);
  return true;
}

void run_gnuplot(const std::string& dir, const std::string& stem) {
  // No shell: gnuplot runs from an argument vector inside the folder, whatever its name holds.
  const std::string log_name = stem + ".gnuplot.log";
  // gnuplot writes these itself: never through a link, into a FIFO or over an input.
  for (const std::string& name : {stem + ".png", stem + ".svg", log_name}) {
    const std::filesystem::path p = std::filesystem::path(dir) / name;
    engine::refuse_symlink(p);
    if (const std::string m = engine::protected_input_of(p); !m.empty()) throw engine::OutputError(m);
  }
  engine::ChildProcess gnuplot;
  gnuplot.argv = {"gnuplot", stem + ".gp"};
  gnuplot.working_directory = dir;
  gnuplot.stderr_file = std::filesystem::path(dir) / log_name;
  const engine::ChildResult run = engine::run_child(gnuplot);
  if (!run.ok())
    throw std::runtime_error("gnuplot failed on " + dir + "/" + stem + ".gp" +
                             (run.started ? " (see " + dir + "/" + log_name + ")" : ": " + run.error));
  std::remove((std::filesystem::path(dir) / log_name).c_str());
}

}  // namespace experiments
