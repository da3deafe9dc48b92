#pragma once
// Up-front estimates of the memory that learning needs, so that sizes which cannot be
// allocated (a --Q of 1000 on a large observation space, a dataset header claiming 1e8
// observations) are refused with the estimate before any work, not with std::bad_alloc.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "learning/agent_spec.hpp"

namespace learning {

struct ControllerShape;   // learning/controller.hpp
struct JointController;

// Bytes of one joint controller's coefficients (mu, lambda0, delta, lambda): from the agents of
// a dataset with `nodes` nodes each (in double: a header may announce sizes that overflow), from
// the controllers' shapes, or of a controller.
double controller_bytes(const std::vector<AgentSpec>& agents, int nodes);
std::size_t controller_bytes(std::span<const ControllerShape> shapes);
std::size_t controller_bytes(const JointController& controller);

// Bytes that PoEM/iSEM need with `slots` concurrent slots and `chunks` E-step chunks: per slot
// three controllers (current, previous, best) and chunks + 1 count tables of the controller's
// size (an upper bound: counts only have rows for observations seen in the data).
double learning_bytes(const std::vector<AgentSpec>& agents, int nodes, int slots, int chunks);

// Physical memory of this machine in bytes (at least 1 GiB if it cannot be read).
double physical_memory_bytes();

// "12.3 GB".
std::string format_bytes(double bytes);

// Throws std::invalid_argument naming `field` (the nodes' option) when learning_bytes exceeds
// the physical memory, or `slots_field` (the slots' option) when one slot alone would fit.
void check_learning_memory(const std::vector<AgentSpec>& agents, int nodes, int slots, int chunks,
                           const std::string& field, const std::string& slots_field = {});

// The most observations x actions per agent a dataset header may announce.
inline constexpr long long kMaxAgentTableCells = 10'000'000;

}  // namespace learning
