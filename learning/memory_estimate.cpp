#include "learning/memory_estimate.hpp"

#include "learning/controller.hpp"

#include <cstdio>
#include <stdexcept>

#include <unistd.h>

namespace learning {

namespace {

// The coefficients of one agent's controller: mu (Q), lambda0 (Q x M), delta (O Q x Q) and
// lambda (O Q x M). The one place that says it.
template <class T>
T controller_doubles(T Q, T O, T M) {
  return Q + Q * M + O * Q * (Q + M);
}

}  // namespace

double controller_bytes(const std::vector<AgentSpec>& agents, int nodes) {
  double doubles = 0.0;
  for (const auto& a : agents) doubles += controller_doubles<double>(nodes, a.observations, a.actions);
  return sizeof(double) * doubles;
}

std::size_t controller_bytes(std::span<const ControllerShape> shapes) {
  std::size_t doubles = 0;
  for (const auto& s : shapes)
    doubles += controller_doubles<std::size_t>(static_cast<std::size_t>(s.nodes), static_cast<std::size_t>(s.observations),
                                               static_cast<std::size_t>(s.actions));
  return doubles * sizeof(double);
}

std::size_t controller_bytes(const JointController& controller) {
  std::vector<ControllerShape> shapes;
  for (const auto& c : controller.agents) shapes.push_back(c.shape);
  return controller_bytes(shapes);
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
