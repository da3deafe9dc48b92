#include "learning/learner_registry.hpp"

#include <algorithm>

namespace learning {

const std::vector<const Learner*>& learners() {
  // One line per learner. New learners go at the end: the order sorts records.
  static const std::vector<std::unique_ptr<Learner>> owned = [] {
    std::vector<std::unique_ptr<Learner>> v;
    v.push_back(make_poem_learner());
    v.push_back(make_isem_learner());
    v.push_back(make_frequency_learner());
    v.push_back(make_awr_learner());
    v.push_back(make_mcem_learner());
    v.push_back(make_row_search_learner());
    return v;
  }();
  static const std::vector<const Learner*> list = [] {
    std::vector<const Learner*> v;
    for (const auto& l : owned) v.push_back(l.get());
    return v;
  }();
  return list;
}

const Learner* find_learner(std::string_view name) {
  for (const Learner* l : learners())
    if (l->name() == name) return l;
  return nullptr;
}

std::string learner_names() {
  std::string out;
  for (const Learner* l : learners()) out += (out.empty() ? "" : ", ") + l->name();
  return out;
}

std::shared_ptr<const LearnerSettings> parse_learner_settings(const Learner& learner, const nlohmann::json& sections,
                                                              const engine::JsonSource& source) {
  const engine::JsonObject top(sections, source);
  const std::vector<std::string> own = learner.sections();
  for (const std::string& key : top.keys())
    if (std::find(own.begin(), own.end(), key) == own.end()) {
      const std::string known = engine::quoted_list(own);
      top.fail(key, "is not a section of learner " + learner.name() +
                        (own.empty() ? " (it has no fields)" : " (its sections: " + known + ")"));
    }
  std::vector<engine::JsonObject> objects;
  objects.reserve(own.size());
  for (const auto& s : own)
    if (top.has(s)) objects.push_back(top.object(s));
  return learner.parse([&](std::string_view name) -> const engine::JsonObject* {
    for (const auto& o : objects)
      if (o.path() == name) return &o;
    return nullptr;
  });
}

std::vector<std::shared_ptr<const LearnerSettings>> parse_learners_from(const engine::JsonObject& top,
                                                                         const std::vector<const Learner*>& learners) {
  std::vector<std::pair<std::string, engine::JsonObject>> sections;
  for (const Learner* l : learners)
    for (const std::string& name : l->sections())
      if (top.has(name) && std::none_of(sections.begin(), sections.end(), [&](const auto& p) { return p.first == name; }))
        sections.emplace_back(name, top.object(name));
  const SectionLookup lookup = [&](std::string_view name) -> const engine::JsonObject* {
    for (const auto& [n, o] : sections)
      if (n == name) return &o;
    return nullptr;
  };
  std::vector<std::shared_ptr<const LearnerSettings>> out;
  for (const Learner* l : learners) out.push_back(l->parse(lookup));
  return out;
}

}  // namespace learning
