#pragma once
// The macro-action observation of the paper's "MacDec-POMDP Representation":
//   O = [self state, self location, location state, second location, second location state]
// self state in {0 not holding, 1 holding}; locations in {0 (muster) .. s-1}; states in
// {0 no victims needing help, 1 needing help (none critical), 2 needing help (critical)}.
// 18 s^2 distinct vectors (648 for s = 6), encoded as one index
//   ((((self * s + loc) * 3 + loc_state) * s + loc2) * 3 + loc2_state).
namespace models {

inline constexpr int kSiteStates = 3;   // 0, 1, 2
inline constexpr int kSelfStates = 2;   // not holding, holding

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

// Number of distinct observations for `sites` sites: 18 s^2.
constexpr int observation_count(int sites) { return kSelfStates * sites * kSiteStates * sites * kSiteStates; }

// Index in [0, observation_count(sites)); every field must be in range.
int encode_observation(const Observation& o, int sites);
// Inverse of encode_observation; throws std::out_of_range for an index outside the range.
Observation decode_observation(int index, int sites);

}  // namespace models
