#pragma once
// Figures of a sweep, drawn with gnuplot from the summary: the chosen metric against the
// sweep's x axis, one line per series with error bars (standard deviation over repetitions),
// and horizontal reference lines for the expert and behaviour policies.
#include <map>
#include <string>
#include <vector>

#include "experiments/sweep/records.hpp"
#include "experiments/sweep/summary.hpp"

namespace experiments {

struct FigureFiles {
  std::string data, script, png, svg;
};

// The rows a figure shows (its filters applied).
std::vector<SummaryRow> figure_rows(const std::vector<SummaryRow>& rows, const FigureSpec& spec);

// Writes <dir>/<stem>.dat and .gp, and runs gnuplot to make .png and .svg, for the rows that
// match the figure's filters. Throws if gnuplot fails. `metric` is a summary metric name
// (e.g. "test_value").
FigureFiles draw_figure(const std::vector<SummaryRow>& rows, const std::vector<ReferenceRow>& references,
                        const FigureSpec& spec, const std::string& metric, const std::string& dir,
                        const std::string& stem);

// The learning curves of the learners that simulate (mcem): their validation value of the
// current controller against the episodes simulated so far, the mean and sd over repetitions at
// each iteration, one series per (learner, rho, K, |Q_n|); the expert and, at each (rho, K), the
// frequency baseline (on-policy) as lines. Nothing is drawn (false) when no record has a curve.
bool draw_curve_figure(const std::map<CellKey, CellRecord>& records, const std::vector<ReferenceRow>& references,
                       const std::string& dir, const std::string& stem);

// The gnuplot script draw_figure writes to <stem>.gp: every string in it is a single-quoted
// literal (engine/gnuplot_text.hpp), so no text of a config can make gnuplot run a command.
std::string figure_gnuplot_script(const std::vector<SummaryRow>& rows, const std::vector<ReferenceRow>& references,
                                  const FigureSpec& spec, const std::string& metric, const std::string& stem);

// Runs gnuplot on <dir>/<stem>.gp inside `dir`; throws if it fails.
void run_gnuplot(const std::string& dir, const std::string& stem);

}  // namespace experiments
