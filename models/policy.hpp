#pragma once
// The policy boundary. At each decision the simulator gives the policy the deciding robot's
// id, type, observation index and valid-macro-action mask, and gets back a macro-action and
// the probability the policy gave it (logged as the behaviour probability). Decisions are
// asynchronous: a robot decides only when its own macro-action ends.
//
// A policy object serves one episode at a time and may keep per-robot memory (an expert's
// patrol index, a controller's node); episodes that run concurrently each get their own
// object from a PolicyFactory. Randomness comes from streams the policy derives itself from
// the EpisodeInfo (policy_stream), never from a shared generator.
// What it implements is defined in docs/sar-domain.md ("Rewards, episodes and policies").
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "engine/random_stream.hpp"

namespace models {

struct RobotInfo {
  std::string_view type_name;
  int type_index = 0;
  int observation_count = 0;
  int macro_action_count = 0;
};

struct EpisodeInfo {
  std::uint64_t master_seed = 0;
  std::uint64_t episode = 0;
  std::span<const RobotInfo> robots;
};

struct DecisionContext {
  int robot = 0;
  int type_index = 0;
  std::string_view type_name;
  int observation = 0;
  std::span<const bool> valid;  // size = the robot's macro-action count; at least one true
  double time = 0.0;
};

struct PolicyChoice {
  int macro_action = 0;
  double probability = 1.0;  // the policy's probability of that macro-action, in (0, 1]
};

class Policy {
 public:
  virtual ~Policy() = default;
  virtual void begin_episode(const EpisodeInfo& info) = 0;
  // Must return a valid macro-action (valid[m] true).
  virtual PolicyChoice decide(const DecisionContext& context) = 0;
};

using PolicyFactory = std::function<std::unique_ptr<Policy>()>;

// Purposes of the random streams of an episode: stream (seed, {episode, purpose, ...}).
enum class StreamPurpose : std::uint64_t {
  victims = 1,
  communication = 2,
  motion = 3,       // per robot: process noise and deadlock escapes
  observation = 4,  // per robot: observation noise
  policy = 5,       // per robot: the acting policy's own draws
};

engine::RandomStream episode_stream(std::uint64_t master_seed, std::uint64_t episode, StreamPurpose purpose,
                                    std::uint64_t index = 0);

// A policy's stream for one robot of the episode (purpose `policy`, sub-stream `tag` for
// policies that need several).
engine::RandomStream policy_stream(const EpisodeInfo& info, int robot, std::uint64_t tag = 0);

// Index of the k-th true entry of `valid`, and the number of true entries.
int nth_valid(std::span<const bool> valid, int k);
int count_valid(std::span<const bool> valid);

}  // namespace models
