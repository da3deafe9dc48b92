#pragma once
// The error a dataset rule throws (learning/dataset.hpp, dataset_limits.hpp). Domain-free.
#include <stdexcept>
#include <string>
#include <utility>

namespace learning {

// A broken dataset rule. field() locates it in the JSON record ("decisions[3][2]", relative to
// the header or to the episode's record; "" for the record as a whole), so that a loader can
// report file, line and field; what() is "field: message".
class DatasetRuleError : public std::invalid_argument {
 public:
  DatasetRuleError(std::string field, const std::string& message)
      : std::invalid_argument(field.empty() ? message : field + ": " + message), field_(std::move(field)), message_(message) {}
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

 private:
  std::string field_, message_;
};

}  // namespace learning
