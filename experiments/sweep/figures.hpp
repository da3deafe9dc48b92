#pragma once
// Figures of a sweep, drawn with gnuplot from the summary: the chosen metric against the
// sweep's x axis, one line per series with error bars (standard deviation over repetitions),
// and horizontal reference lines for the expert and behaviour policies.
#include <string>
#include <vector>

#include "experiments/sweep/summary.hpp"

namespace experiments {

struct FigureFiles {
  std::string data, script, png, svg;
};

// Writes <dir>/<stem>.dat and .gp, and runs gnuplot to make .png and .svg. Throws if gnuplot
// fails. `metric` is a summary metric name (e.g. "test_value").
FigureFiles draw_figure(const std::vector<SummaryRow>& rows, const std::vector<ReferenceRow>& references,
                        SweepAxis x, const std::string& metric, const std::string& title, const std::string& dir,
                        const std::string& stem);

}  // namespace experiments
