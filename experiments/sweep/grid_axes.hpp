#pragma once
// The grid's axes beyond rho, K, M and |Q_n|: any numeric field of a learner's section
// ("mcem.epsilon", "poem.tolerance", "awr.beta") or of the evaluation
// ("evaluation.onpolicy_episodes") can be an axis of a sweep (README, "Grid axes"). An axis is
// data: its name and values travel with every cell key, record, group, figure series and
// claim, and nothing in the sweep names a particular field. The learners' own field lists
// (learning/learner.hpp, Learner::fields) say which names exist.
//
// An axis changes what an algorithm computes only when the algorithm reads its section: an
// evaluation axis applies to every algorithm, "mcem.epsilon" only to the learners that read
// section "mcem". A learner that does not read an axis's section has one cell for all of its
// values, as PoEM has one cell for all M, and stands beside each of them in tables and figures.
#include <compare>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/sweep/algorithms.hpp"

namespace experiments {

// One axis's value in a cell.
struct AxisValue {
  std::string name;  // "section.field"
  double value = 0.0;
  friend bool operator==(const AxisValue&, const AxisValue&) = default;
  friend auto operator<=>(const AxisValue&, const AxisValue&) = default;
};
// A cell's values of the extra axes, sorted by name (records and keys compare them as such).
using AxisValues = std::vector<AxisValue>;

// An extra axis of the grid, as the config gives it.
struct GridAxis {
  std::string name;     // "mcem.epsilon"
  std::string section;  // "mcem", or "evaluation"
  std::string field;    // "epsilon"
  bool integer = false;
  std::vector<double> values;  // in the config's order, distinct
};

// The section of an axis name ("mcem" of "mcem.epsilon"; "" when there is no dot).
std::string axis_section(const std::string& name);
// Whether an axis changes what `a` computes (see above).
bool axis_applies(const std::string& name, Algorithm a);
// The values among `all` that apply to `a`.
AxisValues axes_for(Algorithm a, const AxisValues& all);
// Every combination of the axes' values, the first axis varying slowest; one empty combination
// when there are no extra axes.
std::vector<AxisValues> axis_combinations(const std::vector<GridAxis>& axes);
// The distinct projections of `combinations` onto what applies to `a`, in their order.
std::vector<AxisValues> combinations_for(Algorithm a, const std::vector<AxisValues>& combinations);
// Whether every value of `some` is in `all` (a projection of `all`).
bool is_part_of(const AxisValues& some, const AxisValues& all);
// The combinations of the values found in `present` (each a cell's or group's axes): per axis
// name every value seen, then their product (as axis_combinations).
std::vector<AxisValues> combinations_in(const std::vector<AxisValues>& present);
// " mcem.epsilon=0.05 awr.beta=2" ("" without extra axes): appended to cell and series names.
std::string axes_text(const AxisValues& axes);
// {"mcem.epsilon": 0.05}; integer axes' values written as integers.
nlohmann::json axes_json(const AxisValues& axes);
// The value of axis `name` among `axes`, or nullptr.
const AxisValue* find_axis(const AxisValues& axes, const std::string& name);

}  // namespace experiments
