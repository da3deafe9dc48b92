#include "models/observation.hpp"

#include <stdexcept>
#include <string>

namespace models {

int encode_observation(const Observation& o, int s, int self_states) {
  if (o.self_state < 0 || o.self_state >= self_states || o.location < 0 || o.location >= s || o.location_state < 0 ||
      o.location_state >= kSiteStates || o.second_location < 0 || o.second_location >= s ||
      o.second_location_state < 0 || o.second_location_state >= kSiteStates)
    throw std::out_of_range("encode_observation: a field is out of range");
  return (((o.self_state * s + o.location) * kSiteStates + o.location_state) * s + o.second_location) * kSiteStates +
         o.second_location_state;
}

Observation decode_observation(int index, int s, int self_states) {
  if (index < 0 || index >= observation_count(s, self_states))
    throw std::out_of_range("decode_observation: index " + std::to_string(index) + " is out of range");
  Observation o;
  o.second_location_state = index % kSiteStates;
  index /= kSiteStates;
  o.second_location = index % s;
  index /= s;
  o.location_state = index % kSiteStates;
  index /= kSiteStates;
  o.location = index % s;
  index /= s;
  o.self_state = index;
  return o;
}

}  // namespace models
