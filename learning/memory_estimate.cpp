#include "learning/memory_estimate.hpp"

#include <cstdio>
#include <stdexcept>

#include <unistd.h>

namespace learning {

double controller_bytes(const std::vector<AgentSpec>& agents, int nodes) {
  const double Q = nodes;
  double doubles = 0.0;
  for (const auto& a : agents) {
    const double O = a.observations, M = a.actions;
    doubles += Q + Q * M + O * Q * (Q + M);
  }
  return 8.0 * doubles;
}

double learning_bytes(const std::vector<AgentSpec>& agents, int nodes, int slots, int chunks) {
  return controller_bytes(agents, nodes) * static_cast<double>(slots) * (3.0 + static_cast<double>(chunks) + 1.0);
}

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 1024.0 * 1024.0 * 1024.0;
  return static_cast<double>(pages) * static_cast<double>(page);
}

std::string format_bytes(double bytes) {
  char text[64];
  if (bytes >= 1e12)
    std::snprintf(text, sizeof text, "%.3g TB", bytes / 1e12);
  else if (bytes >= 1e9)
    std::snprintf(text, sizeof text, "%.3g GB", bytes / 1e9);
  else
    std::snprintf(text, sizeof text, "%.3g MB", bytes / 1e6);
  return text;
}

void check_learning_memory(const std::vector<AgentSpec>& agents, int nodes, int slots, int chunks,
                           const std::string& field, const std::string& slots_field) {
  const double need = learning_bytes(agents, nodes, slots, chunks), have = physical_memory_bytes();
  // The option to name: the slots' when one slot would fit.
  const std::string who = !slots_field.empty() && slots > 1 && learning_bytes(agents, nodes, 1, chunks) <= have
                              ? slots_field + " " + std::to_string(slots) + " (with " + field + " " + std::to_string(nodes) + ")"
                              : field + " " + std::to_string(nodes);
  if (need > have)
    throw std::invalid_argument(who + ": learning " + std::to_string(slots) +
                                " slot(s) with " + std::to_string(nodes) + " nodes per agent needs about " +
                                format_bytes(need) + " (one controller: " + format_bytes(controller_bytes(agents, nodes)) +
                                "), more than the " + format_bytes(have) + " of this machine");
}

}  // namespace learning
