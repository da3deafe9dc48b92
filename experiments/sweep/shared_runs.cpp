#include "experiments/sweep/shared_runs.hpp"

#include <utility>

#include "engine/hash.hpp"

namespace experiments {

FirstRunKey::FirstRunKey(double rho_, int repetition_, int K_, int Q_, AxisValues axes_)
    : rho(rho_), repetition(repetition_), K(K_), Q(Q_), axes(std::move(axes_)) {
  engine::Fnv1a h;
  h.add_double(rho);
  for (const int v : {repetition, K, Q}) h.add_word(static_cast<std::uint64_t>(v));
  for (const AxisValue& a : axes) {
    h.add(a.name);
    h.add_double(a.value);
  }
  digest = h.value;
}

}  // namespace experiments
