#pragma once
// A victim's state and its name: the one table the simulator writes into traces
// (models/trace.cpp, models/trace_format.md: steps[i].victims) and the renderer reads back
// (experiments/render/trace_reader.cpp). The states are those of docs/sar-domain.md ("World and
// victims"). Its own header, light enough for readers of traces that never simulate.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace models {

enum class VictimStatus : std::uint8_t { waiting, carried, delivered, dead };

// By VictimStatus value.
inline constexpr std::array<const char*, 4> kVictimStatusNames{"waiting", "carried", "delivered", "dead"};

constexpr const char* victim_status_name(VictimStatus s) {
  const auto i = static_cast<std::size_t>(s);
  return i < kVictimStatusNames.size() ? kVictimStatusNames[i] : "?";
}

// The state of that name; nullopt for any other text.
constexpr std::optional<VictimStatus> parse_victim_status(std::string_view name) {
  for (std::size_t i = 0; i < kVictimStatusNames.size(); ++i)
    if (name == kVictimStatusNames[i]) return static_cast<VictimStatus>(i);
  return std::nullopt;
}

}  // namespace models
