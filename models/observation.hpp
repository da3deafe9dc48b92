#pragma once
// The macro-action observation of the paper's "MacDec-POMDP Representation":
//   O = [self state, self location, location state, second location, second location state]
// self state: the number of victims it carries, in {0 .. S-1} with S = max(2, capacity + 1)
// self states (so {0 not holding, 1 holding} for the paper's robots, which carry at most one);
// locations in {0 (muster) .. s-1}; states in {0 no victims needing help, 1 needing help (none
// critical), 2 needing help (critical)}. 9 S s^2 distinct vectors (18 s^2 = 648 for S = 2,
// s = 6), encoded as one index
//   ((((self * s + loc) * 3 + loc_state) * s + loc2) * 3 + loc2_state)
// so that the indices of a robot carrying at most one are the same whatever its capacity.
// What it implements is defined in docs/sar-domain.md ("Observations").
namespace models {

inline constexpr int kSiteStates = 3;   // 0, 1, 2
inline constexpr int kSelfStates = 2;   // not holding, holding: the paper's (capacity <= 1)

// Self states of a robot that carries at most `carry_capacity` victims at once.
constexpr int self_state_count(int carry_capacity) { return carry_capacity + 1 > kSelfStates ? carry_capacity + 1 : kSelfStates; }

struct Observation {
  int self_state = 0;
  int location = 0;
  int location_state = 0;
  int second_location = 0;
  int second_location_state = 0;
};

inline bool operator==(const Observation& a, const Observation& b) {
  return a.self_state == b.self_state && a.location == b.location && a.location_state == b.location_state &&
         a.second_location == b.second_location && a.second_location_state == b.second_location_state;
}

// Number of distinct observations for `sites` sites and `self_states` self states: 9 S s^2
// (18 s^2 by default).
constexpr int observation_count(int sites, int self_states = kSelfStates) {
  return self_states * sites * kSiteStates * sites * kSiteStates;
}

// Index in [0, observation_count(sites, self_states)); every field must be in range.
int encode_observation(const Observation& o, int sites, int self_states = kSelfStates);
// Inverse of encode_observation; throws std::out_of_range for an index outside the range.
Observation decode_observation(int index, int sites, int self_states = kSelfStates);

}  // namespace models
