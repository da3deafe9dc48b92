// macdec.SarEnv: the SAR simulator as a step-by-step multi-agent environment in the shape of
// PettingZoo's ParallelEnv, on the simulator's step API (models::Simulator::start / choose).
// Macro-actions are asynchronous: step() runs the simulator to the next decision of any robot;
// simultaneous decisions come one per step, in the simulator's order, at the same time. The
// hand-coded expert advises at every decision exactly as `simulate --policy expert` runs it
// (ExpertPolicy::recommend, then commit of the macro-action executed), so an episode driven by
// expert_action is the command line's bit for bit.
#include <cmath>
#include <optional>

#include "common.hpp"
#include "experiments/render/svg_render.hpp"
#include "experiments/render/trace_reader.hpp"
#include "models/motion/geometry.hpp"
#include "models/observation.hpp"
#include "models/policies/expert_policy.hpp"
#include "models/simulator.hpp"
#include "models/trace.hpp"
#include "models/victim_status.hpp"

namespace macdec_python {

namespace {

// The keys of the returned dicts, made once.
struct Keys {
  py::str mac_done{"mac_done"}, action_mask{"action_mask"}, expert_action{"expert_action"}, time{"time"};
};

class SarEnv {
 public:
  explicit SarEnv(const ScenarioHandle& scenario)
      : handle_(scenario), sim_(*scenario.scenario), expert_(*scenario.scenario),
        names_(scenario_agent_names(*scenario.scenario)) {
    const int n = sim_.robot_count();
    for (int r = 0; r < n; ++r) {
      py_names_.emplace_back(names_[static_cast<std::size_t>(r)]);
      mask_sizes_.push_back(static_cast<std::size_t>(sim_.macro_action_count(r)));
      observation_spaces_.push_back(discrete(sim_.observation_count() + 1));
      action_spaces_.push_back(discrete(sim_.macro_action_count(r)));
    }
    observation_.assign(static_cast<std::size_t>(n), start_observation());
    expert_choice_.assign(static_cast<std::size_t>(n), -1);
    masks_.resize(static_cast<std::size_t>(n));
  }

  py::list possible_agents() const { return names_list(); }
  py::list agents() const { return started_ && !sim_over() ? names_list() : py::list(); }
  double gamma() const { return handle_.scenario->discount; }
  int max_num_agents() const { return sim_.robot_count(); }

  // "start" (the extra index observation_count) until an agent's first decision, as in the
  // Dec-POMDP convention: a deciding agent's observation is always a real one.
  const py::object& observation_space(const py::object& agent) const {
    return observation_spaces_[static_cast<std::size_t>(agent_index(agent, names_, "observation_space"))];
  }
  const py::object& action_space(const py::object& agent) const {
    return action_spaces_[static_cast<std::size_t>(agent_index(agent, names_, "action_space"))];
  }

  py::tuple reset(const std::optional<std::uint64_t>& seed, const std::optional<py::dict>& options) {
    counter_.reset(seed, options, started_);
    std::fill(observation_.begin(), observation_.end(), start_observation());
    std::fill(expert_choice_.begin(), expert_choice_.end(), -1);
    for (std::size_t r = 0; r < masks_.size(); ++r) masks_[r] = empty_mask(r);
    expert_.begin_episode(models::EpisodeInfo{counter_.seed, counter_.episode, sim_.robots()});
    rewards_seen_ = 0;
    previous_time_ = 0.0;
    started_ = true;
    sim_.start(counter_.seed, counter_.episode, models::RunOptions{}, out_);
    take_decision();
    return py::make_tuple(observations(), infos());
  }

  py::tuple step(const py::handle& actions) {
    if (!started_) throw py::value_error("step: call reset() first");
    if (sim_over()) throw py::value_error("step: the episode is over; call reset()");
    if (!py::isinstance<py::dict>(actions))
      throw py::value_error("step: actions must be a dict keyed by agent, got " +
                            std::string(py::str(actions.get_type().attr("__name__"))));
    const py::dict acts = py::reinterpret_borrow<py::dict>(actions);
    for (const auto& item : acts) agent_key_index(item.first, names_, "step");
    const models::DecisionContext& c = sim_.pending();
    const int r = c.robot;
    const py::str& name = py_names_[static_cast<std::size_t>(r)];
    if (!acts.contains(name))
      throw py::value_error("step: agent '" + names_[static_cast<std::size_t>(r)] +
                            "' decides now (mac_done) but has no action");
    const py::handle a = acts[name];
    const int m = checked_action(r, a, c);
    sim_.choose(models::PolicyChoice{m, 1.0});
    expert_.commit(r, m);
    const double reward = collect_reward();
    take_decision();
    py::dict rewards, terminations, truncations;
    const bool over = sim_over();
    const bool truncated = over && out_.summary.alive > 0;  // the horizon ended it
    const py::float_ rw(reward);
    const py::bool_ term(over && !truncated), trunc(truncated);
    for (const py::str& n : py_names_) {
      rewards[n] = rw;
      terminations[n] = term;
      truncations[n] = trunc;
    }
    return py::make_tuple(observations(), rewards, terminations, truncations, infos());
  }

  py::dict state() {
    py::dict d;
    const auto robots = sim_.snapshot();
    const auto victims = sim_.victims();
    const auto nr = static_cast<py::ssize_t>(robots.size()), nv = static_cast<py::ssize_t>(victims.size());
    py::array_t<double> pose({nr, py::ssize_t{3}});
    py::array_t<int> carrying(nr), running(nr);
    for (py::ssize_t r = 0; r < nr; ++r) {
      const auto& s = robots[static_cast<std::size_t>(r)];
      pose.mutable_at(r, 0) = s.pose.position.x();
      pose.mutable_at(r, 1) = s.pose.position.y();
      pose.mutable_at(r, 2) = models::motion::wrap_angle(s.pose.heading);  // as traces give it
      carrying.mutable_at(r) = s.carrying;
      running.mutable_at(r) = s.macro_action;
    }
    py::array_t<double> position({nv, py::ssize_t{2}}), health(nv);
    py::array_t<int> status(nv), site(nv), carrier(nv);
    const double t = sim_.now();
    for (py::ssize_t v = 0; v < nv; ++v) {
      const models::Victim& victim = victims[static_cast<std::size_t>(v)];
      position.mutable_at(v, 0) = victim.position.x();
      position.mutable_at(v, 1) = victim.position.y();
      status.mutable_at(v) = static_cast<int>(victim.status);
      site.mutable_at(v) = victim.site;
      carrier.mutable_at(v) = victim.carrier;
      health.mutable_at(v) = victim.health(t);
    }
    d["time"] = t;
    d["robot_pose"] = pose;
    d["robot_carrying"] = carrying;
    d["robot_macro_action"] = running;
    d["victim_position"] = position;
    d["victim_site"] = site;
    d["victim_status"] = status;
    d["victim_carrier"] = carrier;
    d["victim_health"] = health;
    py::tuple names(models::kVictimStatusNames.size());  // by status value, the traces' names
    for (std::size_t i = 0; i < models::kVictimStatusNames.size(); ++i) names[i] = models::kVictimStatusNames[i];
    d["victim_status_names"] = names;
    return d;
  }

  // The picture of the current scene, drawn by experiments/render from a one-step trace of the
  // state now (the same recorder as `simulate --trace`).
  std::string render() {
    if (!started_) throw py::value_error("render: call reset() first");
    const models::Scenario& s = *handle_.scenario;
    models::TraceRecorder recorder;
    recorder.begin(s, counter_.seed, counter_.episode, sim_.victims());
    recorder.step(sim_.now(), true, sim_.snapshot(), sim_.victims());
    models::EpisodeSummary summary = out_.summary;
    summary.length = sim_.now();
    recorder.end(summary);
    nlohmann::json doc = recorder.document();
    doc["critical_health"] = s.victims.critical_health;
    const experiments::render::Trace trace =
        experiments::render::parse_trace(doc, "(SarEnv " + s.name + ", seed " + std::to_string(counter_.seed) + ", episode " +
                                                  std::to_string(counter_.episode) + ")");
    return experiments::render::render_svg(trace, sim_.now());
  }

  // The episode so far, as the simulator sums it (EpisodeSummary; final once the episode is over).
  py::dict summary() const {
    py::dict d;
    const models::EpisodeSummary& s = out_.summary;
    d["discounted_return"] = s.discounted_return;
    d["undiscounted_return"] = s.undiscounted_return;
    d["saved"] = s.saved;
    d["lost"] = s.lost;
    d["alive"] = s.alive;
    d["length"] = sim_over() ? s.length : sim_.now();
    d["decisions"] = s.decisions;
    d["seed"] = counter_.seed;
    d["episode"] = counter_.episode;
    d["over"] = sim_over();
    return d;
  }

  double time() const { return sim_.now(); }
  int start_observation() const { return sim_.observation_count(); }

 private:
  bool sim_over() const { return started_ && !sim_.deciding(); }

  py::list names_list() const {
    py::list l;
    for (const py::str& n : py_names_) l.append(n);
    return l;
  }

  py::array_t<bool> empty_mask(std::size_t r) const {
    py::array_t<bool> a(static_cast<py::ssize_t>(mask_sizes_[r]));
    std::fill(a.mutable_data(), a.mutable_data() + mask_sizes_[r], false);
    a.attr("setflags")(py::arg("write") = false);
    return a;
  }

  // The pending decision (if any) becomes the deciding agent's observation, mask and advice.
  void take_decision() {
    decider_ = -1;
    if (!sim_.deciding()) return;
    const models::DecisionContext& c = sim_.pending();
    decider_ = c.robot;
    const auto r = static_cast<std::size_t>(c.robot);
    observation_[r] = c.observation;
    expert_choice_[r] = expert_.recommend(c);
    py::array_t<bool> mask = bool_array(c.valid.data(), c.valid.size());
    mask.attr("setflags")(py::arg("write") = false);
    masks_[r] = std::move(mask);
  }

  // The team reward since the previous step, each reward discounted to the previous step's time.
  double collect_reward() {
    const auto& rewards = out_.log.rewards;
    double sum = 0.0;
    for (; rewards_seen_ < rewards.size(); ++rewards_seen_)
      sum += std::pow(handle_.scenario->discount, rewards[rewards_seen_].time - previous_time_) *
             rewards[rewards_seen_].value;
    previous_time_ = sim_.now();
    return sum;
  }

  int checked_action(int r, const py::handle& a, const models::DecisionContext& c) const {
    const std::string& agent = names_[static_cast<std::size_t>(r)];
    const std::optional<long long> value = integer_value(a);
    if (!value)
      throw py::value_error("step: agent '" + agent + "': action " + py::repr(a).cast<std::string>() +
                            " is not an integer macro-action index");
    const long long m = *value;
    if (m < 0 || m >= static_cast<long long>(c.valid.size()) || !c.valid[static_cast<std::size_t>(m)]) {
      std::string valid;
      for (std::size_t k = 0; k < c.valid.size(); ++k)
        if (c.valid[k]) valid += (valid.empty() ? "" : ", ") + std::to_string(k);
      throw py::value_error("step: agent '" + agent + "': macro-action " + std::to_string(m) +
                            " is not in its initiation set (valid now: " + valid + ")");
    }
    return static_cast<int>(m);
  }

  py::dict observations() const {
    py::dict d;
    for (std::size_t r = 0; r < py_names_.size(); ++r) d[py_names_[r]] = py::int_(observation_[r]);
    return d;
  }

  py::dict infos() const {
    static const Keys& keys = *new Keys;  // never destroyed: it would outlive the interpreter
    py::dict d;
    const py::float_ t(sim_.now());
    for (std::size_t r = 0; r < py_names_.size(); ++r) {
      py::dict info;
      info[keys.mac_done] = py::bool_(static_cast<int>(r) == decider_);
      info[keys.action_mask] = masks_[r];
      info[keys.expert_action] = py::int_(expert_choice_[r]);
      info[keys.time] = t;
      d[py_names_[r]] = std::move(info);
    }
    return d;
  }

  ScenarioHandle handle_;
  models::Simulator sim_;
  models::ExpertPolicy expert_;
  models::EpisodeResult out_;
  std::vector<std::string> names_;
  std::vector<py::str> py_names_;
  std::vector<std::size_t> mask_sizes_;
  std::vector<int> observation_, expert_choice_;
  std::vector<py::array_t<bool>> masks_;
  std::vector<py::object> observation_spaces_, action_spaces_;
  int decider_ = -1;
  EpisodeCounter counter_;  // the master seed and the episode of the last reset
  bool started_ = false;
  std::size_t rewards_seen_ = 0;
  double previous_time_ = 0.0;
};

}  // namespace

void bind_sar_env(py::module_& m) {
  py::class_<SarEnv>(m, "SarEnv",
                     "The SAR simulator as a parallel multi-agent environment with asynchronous macro-actions "
                     "(PettingZoo ParallelEnv shape).")
      .def(py::init<const ScenarioHandle&>(), py::arg("scenario"))
      .def_property_readonly("possible_agents", &SarEnv::possible_agents)
      .def_property_readonly("agents", &SarEnv::agents)
      .def_property_readonly("num_agents", [](const SarEnv& e) { return py::len(e.agents()); })
      .def_property_readonly("max_num_agents", &SarEnv::max_num_agents)
      .def_property_readonly("gamma", &SarEnv::gamma, "discount per second")
      .def_property_readonly("time", &SarEnv::time)
      .def_property_readonly("metadata", [](const SarEnv&) {
        py::dict d;
        d["name"] = "macdec_sar";
        d["render_modes"] = py::make_tuple("svg");
        return d;
      })
      .def_property_readonly("render_mode", [](const SarEnv&) { return "svg"; })
      .def("observation_space", &SarEnv::observation_space, py::arg("agent"))
      .def("action_space", &SarEnv::action_space, py::arg("agent"))
      .def_property_readonly("start_observation", &SarEnv::start_observation,
                             "The observation of an agent before its first decision.")
      .def("reset", &SarEnv::reset, py::arg("seed") = py::none(), py::arg("options") = py::none())
      .def("step", &SarEnv::step, py::arg("actions"))
      .def("state", &SarEnv::state)
      .def("render", &SarEnv::render, "The current scene as SVG text.")
      .def("summary", &SarEnv::summary)
      .def("close", [](SarEnv&) {});
}

}  // namespace macdec_python
