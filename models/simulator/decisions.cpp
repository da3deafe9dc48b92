// Sensing, observations and decisions: what a robot senses at a site, the observation it
// decides on, the policy call and its checks.
#include <stdexcept>
#include <string>

#include "models/simulator/simulator_impl.hpp"

namespace models {

int Simulator::Impl::noisy(RobotRuntime& rt, int state) {
  if (scenario.observation_noise > 0.0 && rt.observation.bernoulli(scenario.observation_noise))
    return rt.observation.uniform_int(0, kSiteStates - 1);
  return state;
}

DecisionContext Simulator::Impl::observe(int r) {
  RobotRuntime& rt = robot(r);
  const int here = sense_here(rt);
  Observation o;
  // How many it carries (0/1 for a robot that carries at most one).
  o.self_state = static_cast<int>(rt.carrying.size());
  // Outside every site (after a timeout, or a carried victim's death on the way): the site
  // it was last in.
  o.location = here >= 0 ? here : rt.last_site;
  o.location_state = noisy(rt, rt.knowledge.report(o.location).state);
  const int second = rt.knowledge.second_location(o.location);
  if (second < 0) {
    o.second_location = o.location;
    o.second_location_state = o.location_state;
  } else {
    o.second_location = second;
    o.second_location_state = noisy(rt, rt.knowledge.report(second).state);
  }
  rt.knowledge.clear_fresh();
  rt.ma.observation = o;
  const int index = encode_observation(o, scenario.site_count(), rt.type->self_state_count());
  const int n = rt.type->macro_action_count();
  std::span<bool> mask(rt.mask.get(), static_cast<std::size_t>(n));
  rt.type->initiation_mask(o, mask);

  DecisionContext ctx;
  ctx.robot = r;
  ctx.type_index = rt.type_index;
  ctx.type_name = rt.type->name();
  ctx.observation = index;
  ctx.valid = std::span<const bool>(mask.data(), mask.size());
  ctx.time = now();
  return ctx;
}

void Simulator::Impl::decide(int r) {
  const DecisionContext ctx = observe(r);
  if (stepping) {  // the choice comes from Simulator::choose
    pending = ctx;
    paused = true;
    return;
  }
  const PolicyChoice choice = policy->decide(ctx);
  if (choice.macro_action < 0 || choice.macro_action >= static_cast<int>(ctx.valid.size()) ||
      !ctx.valid[static_cast<std::size_t>(choice.macro_action)])
    throw std::logic_error("policy chose macro-action " + std::to_string(choice.macro_action) + " for robot " +
                           std::to_string(r) + ", which is not in the initiation set");
  if (!(choice.probability > 0.0 && choice.probability <= 1.0))
    throw std::logic_error("policy returned a probability outside (0, 1]");
  apply_choice(r, ctx.observation, choice);
}

void Simulator::Impl::apply_choice(int r, int index, const PolicyChoice& choice) {
  RobotRuntime& rt = robot(r);
  const Observation& o = rt.ma.observation;
  out->log.decisions.push_back(engine::Decision{now(), r, index, choice.macro_action, choice.probability});
  out->summary.decisions[static_cast<std::size_t>(r)] += 1;
  if (recording()) {
    EventRecord e = make_record(EventKind::decision, r);
    e.macro_action = choice.macro_action;
    e.observation = index;
    e.probability = choice.probability;
    e.site = o.location;
    record(e);
  }
  start_macro_action(rt, choice.macro_action);
}

}  // namespace models
