#pragma once
// The record of one simulated episode of a macro-action decision process: what every
// agent observed and chose at each of its (asynchronous) decisions, and the joint rewards.
// Plain data, produced by simulators and consumed by learners.
// What it implements is defined in docs/learning.md ("Data").
#include <vector>

namespace engine {

struct Decision {
  double time = 0.0;         // when the agent's previous macro-action ended
  int agent = 0;             // index of the deciding agent
  int observation = 0;       // macro-action observation index
  int action = 0;            // chosen macro-action index
  double probability = 1.0;  // probability the acting policy gave that macro-action
};

struct Reward {
  double time = 0.0;
  double value = 0.0;
};

struct EpisodeLog {
  std::vector<Decision> decisions;  // ordered by time, ties in the order they were taken
  std::vector<Reward> rewards;      // ordered by time
};

inline bool operator==(const Decision& a, const Decision& b) {
  return a.time == b.time && a.agent == b.agent && a.observation == b.observation &&
         a.action == b.action && a.probability == b.probability;
}
inline bool operator==(const Reward& a, const Reward& b) { return a.time == b.time && a.value == b.value; }
inline bool operator==(const EpisodeLog& a, const EpisodeLog& b) {
  return a.decisions == b.decisions && a.rewards == b.rewards;
}

}  // namespace engine
