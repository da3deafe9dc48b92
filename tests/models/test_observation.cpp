#include <catch2/catch.hpp>

#include <set>

#include "models/observation.hpp"

using namespace models;

TEST_CASE("observation encoding is a bijection on all 648 values for 6 sites", "[models][observation]") {
  constexpr int s = 6;
  REQUIRE(observation_count(s) == 648);
  std::set<int> seen;
  for (int self = 0; self < 2; ++self)
    for (int loc = 0; loc < s; ++loc)
      for (int ls = 0; ls < 3; ++ls)
        for (int loc2 = 0; loc2 < s; ++loc2)
          for (int ls2 = 0; ls2 < 3; ++ls2) {
            const Observation o{self, loc, ls, loc2, ls2};
            const int i = encode_observation(o, s);
            REQUIRE(i >= 0);
            REQUIRE(i < 648);
            REQUIRE(decode_observation(i, s) == o);
            seen.insert(i);
          }
  REQUIRE(seen.size() == 648);
  for (int i = 0; i < 648; ++i) REQUIRE(encode_observation(decode_observation(i, s), s) == i);
}

TEST_CASE("observation index follows the spec's formula", "[models][observation]") {
  const int s = 6;
  const Observation o{1, 4, 2, 3, 1};
  REQUIRE(encode_observation(o, s) == ((((1 * s + 4) * 3 + 2) * s + 3) * 3 + 1));
  REQUIRE_THROWS_AS(decode_observation(648, s), std::out_of_range);
  REQUIRE_THROWS_AS(decode_observation(-1, s), std::out_of_range);
  REQUIRE_THROWS_AS(encode_observation(Observation{2, 0, 0, 0, 0}, s), std::out_of_range);
  REQUIRE(observation_count(3) == 18 * 9);
}
