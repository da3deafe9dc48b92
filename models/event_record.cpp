#include "models/event_record.hpp"

namespace models {

const char* event_kind_name(EventKind k) {
  const auto i = static_cast<std::size_t>(k);
  return i < kEventKindNames.size() ? kEventKindNames[i] : "?";
}

const char* end_reason_name(EndReason r) {
  const auto i = static_cast<std::size_t>(r);
  return i < kEndReasonNames.size() ? kEndReasonNames[i] : "?";
}

}  // namespace models
