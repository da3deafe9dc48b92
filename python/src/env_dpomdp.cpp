// macdec.DecPomdpEnv: a .dpomdp problem as a parallel multi-agent environment. Every agent decides
// at every step (mac_done is true for all, every action is allowed). expert_action is the
// reference policy's draw: uniform random (as `collect --problem --policy random`) or a
// controller, mixed with the uniform choice (as `collect --policy mixed --controller C --mix
// 1 - epsilon`), drawing from the streams collect uses, so an episode driven by expert_action is
// `collect --problem`'s episode of the same seed and index, decision for decision.
#include <optional>

#include "common.hpp"
#include "experiments/dpomdp/collect_evaluate.hpp"
#include "models/dpomdp/dpomdp_simulator.hpp"

namespace macdec_python {

namespace {

namespace dp = models::dpomdp;

class DecPomdpEnv {
 public:
  DecPomdpEnv(const ProblemHandle& problem, int horizon, std::optional<double> discount,
              std::optional<ControllerHandle> reference, double epsilon)
      : handle_(problem), model_(*problem.model), sim_(model_), names_(problem_agent_names(model_)) {
    if (horizon < 1) throw py::value_error("DecPomdpEnv: horizon must be at least 1, got " + std::to_string(horizon));
    horizon_ = horizon;
    discount_ = discount ? *discount : model_.discount;
    if (!(discount_ > 0.0 && discount_ <= 1.0))
      throw py::value_error("DecPomdpEnv: the discount must be in (0, 1], got " + std::to_string(discount_) +
                            (discount ? "" : " (the file's discount line; pass discount=)"));
    if (!(epsilon >= 0.0 && epsilon <= 1.0))
      throw py::value_error("DecPomdpEnv: epsilon must be in [0, 1], got " + std::to_string(epsilon));
    const int N = model_.agents();
    if (reference) {
      experiments::dpomdp::check_controller_fits(model_, *reference->controller);
      behaviour_ = experiments::dpomdp::mixed_controller(*reference->controller, 1.0 - epsilon);
    }
    for (int n = 0; n < N; ++n) {
      py_names_.emplace_back(names_[static_cast<std::size_t>(n)]);
      observation_spaces_.push_back(discrete(model_.observations(n) + 1));
      action_spaces_.push_back(discrete(model_.actions(n)));
      if (reference)
        policies_.push_back(std::make_unique<experiments::dpomdp::ControllerAgent>(behaviour_.agents[static_cast<std::size_t>(n)]));
      else
        policies_.push_back(std::make_unique<dp::UniformPolicy>(model_.actions(n)));
    }
    observation_.assign(static_cast<std::size_t>(N), 0);
    advice_.assign(static_cast<std::size_t>(N), 0);
    act_.assign(static_cast<std::size_t>(N), 0);
  }

  py::list possible_agents() const {
    py::list l;
    for (const py::str& n : py_names_) l.append(n);
    return l;
  }
  py::list agents() const { return started_ && t_ < horizon_ ? possible_agents() : py::list(); }

  const py::object& observation_space(const py::object& agent) const {
    return observation_spaces_[static_cast<std::size_t>(agent_index(agent, names_, "observation_space"))];
  }
  const py::object& action_space(const py::object& agent) const {
    return action_spaces_[static_cast<std::size_t>(agent_index(agent, names_, "action_space"))];
  }

  py::tuple reset(const std::optional<std::uint64_t>& seed, const std::optional<py::dict>& options) {
    counter_.reset(seed, options, started_);
    // The streams of experiments::dpomdp::collect_dataset: world (seed, {k, 0}), agent n (seed, {k, 1, n}).
    const int N = model_.agents();
    world_.emplace(counter_.seed, std::initializer_list<std::uint64_t>{counter_.episode, 0});
    streams_.clear();
    for (int n = 0; n < N; ++n)
      streams_.emplace_back(counter_.seed, std::initializer_list<std::uint64_t>{counter_.episode, 1, static_cast<std::uint64_t>(n)});
    sim_.reset(*world_);
    for (int n = 0; n < N; ++n) policies_[static_cast<std::size_t>(n)]->reset(streams_[static_cast<std::size_t>(n)]);
    for (int n = 0; n < N; ++n) observation_[static_cast<std::size_t>(n)] = model_.observations(n);  // "start"
    t_ = 0;
    weight_ = 1.0;
    return_ = 0.0;
    rewards_.clear();
    started_ = true;
    advise();
    return py::make_tuple(observations(), infos());
  }

  py::tuple step(const py::handle& actions) {
    if (!started_) throw py::value_error("step: call reset() first");
    if (t_ >= horizon_) throw py::value_error("step: the episode is over; call reset()");
    if (!py::isinstance<py::dict>(actions))
      throw py::value_error("step: actions must be a dict keyed by agent, got " +
                            std::string(py::str(actions.get_type().attr("__name__"))));
    const py::dict acts = py::reinterpret_borrow<py::dict>(actions);
    for (const auto& item : acts) agent_key_index(item.first, names_, "step");
    const int N = model_.agents();
    for (int n = 0; n < N; ++n) {
      const std::string& agent = names_[static_cast<std::size_t>(n)];
      const py::str& key = py_names_[static_cast<std::size_t>(n)];
      if (!acts.contains(key)) throw py::value_error("step: agent '" + agent + "' decides now (mac_done) but has no action");
      const py::handle a = acts[key];
      const std::optional<long long> value = integer_value(a);
      if (!value)
        throw py::value_error("step: agent '" + agent + "': action " + py::repr(a).cast<std::string>() +
                              " is not an integer action index");
      const long long m = *value;
      if (m < 0 || m >= model_.actions(n))
        throw py::value_error("step: agent '" + agent + "': action " + std::to_string(m) + " is outside [0, " +
                              std::to_string(model_.actions(n)) + ")");
      act_[static_cast<std::size_t>(n)] = static_cast<int>(m);
    }
    const auto s = sim_.step(model_.joint_action(act_), *world_);
    // The arithmetic of models::dpomdp::run_episode's discounted return.
    return_ += weight_ * s.reward;
    weight_ *= discount_;
    rewards_.push_back(s.reward);
    model_.split_joint_observation(s.joint_observation, observation_);
    t_ += 1;
    if (t_ < horizon_) advise();
    py::dict rewards, terminations, truncations;
    for (const py::str& n : py_names_) {
      rewards[n] = s.reward;  // received at step t, discounted to the step's own time t
      terminations[n] = false;
      truncations[n] = t_ >= horizon_;
    }
    return py::make_tuple(observations(), rewards, terminations, truncations, infos());
  }

  py::dict state() const {
    py::dict d;
    d["time"] = t_;
    d["state"] = sim_.state();
    d["state_name"] = model_.state_names[static_cast<std::size_t>(sim_.state())];
    return d;
  }

  py::dict summary() const {
    py::dict d;
    d["discounted_return"] = return_;
    d["rewards"] = rewards_;
    d["steps"] = t_;
    d["decisions"] = std::vector<int>(names_.size(), t_);
    d["seed"] = counter_.seed;
    d["episode"] = counter_.episode;
    d["over"] = started_ && t_ >= horizon_;
    return d;
  }

  int horizon() const { return horizon_; }
  double gamma() const { return discount_; }

 private:
  // The reference policy's actions for this step, in agent order (as run_episode draws them).
  void advise() {
    for (int n = 0; n < model_.agents(); ++n)
      advice_[static_cast<std::size_t>(n)] =
          policies_[static_cast<std::size_t>(n)]->act(observation_[static_cast<std::size_t>(n)], t_ == 0).action;
  }

  py::dict observations() const {
    py::dict d;
    for (std::size_t n = 0; n < py_names_.size(); ++n) d[py_names_[n]] = observation_[n];
    return d;
  }

  py::dict infos() const {
    py::dict d;
    const bool deciding = t_ < horizon_;
    for (std::size_t n = 0; n < py_names_.size(); ++n) {
      py::array_t<bool> mask(model_.actions(static_cast<int>(n)));
      std::fill(mask.mutable_data(), mask.mutable_data() + mask.size(), deciding);
      py::dict info;
      info["mac_done"] = deciding;
      info["action_mask"] = mask;
      info["expert_action"] = deciding ? advice_[n] : -1;
      info["time"] = static_cast<double>(t_);
      d[py_names_[n]] = std::move(info);
    }
    return d;
  }

  ProblemHandle handle_;
  const dp::Model& model_;
  dp::Simulator sim_;
  std::vector<std::string> names_;
  std::vector<py::str> py_names_;
  std::vector<py::object> observation_spaces_, action_spaces_;
  learning::JointController behaviour_;
  std::vector<std::unique_ptr<dp::AgentPolicy>> policies_;
  std::optional<engine::RandomStream> world_;
  std::vector<engine::RandomStream> streams_;
  std::vector<int> observation_, advice_, act_;
  std::vector<double> rewards_;
  int horizon_ = 1, t_ = 0;
  double discount_ = 1.0, weight_ = 1.0, return_ = 0.0;
  EpisodeCounter counter_;  // the master seed and the episode of the last reset
  bool started_ = false;
};

}  // namespace

void bind_dpomdp_env(py::module_& m) {
  py::class_<DecPomdpEnv>(m, "DecPomdpEnv",
                          "A Dec-POMDP problem as a parallel multi-agent environment (PettingZoo ParallelEnv shape).")
      .def(py::init<const ProblemHandle&, int, std::optional<double>, std::optional<ControllerHandle>, double>(),
           py::arg("problem"), py::arg("horizon"), py::arg("discount") = py::none(), py::arg("reference") = py::none(),
           py::arg("epsilon") = 0.0)
      .def_property_readonly("possible_agents", &DecPomdpEnv::possible_agents)
      .def_property_readonly("agents", &DecPomdpEnv::agents)
      .def_property_readonly("num_agents", [](const DecPomdpEnv& e) { return py::len(e.agents()); })
      .def_property_readonly("max_num_agents", [](const DecPomdpEnv& e) { return py::len(e.possible_agents()); })
      .def_property_readonly("gamma", &DecPomdpEnv::gamma, "discount per step")
      .def_property_readonly("horizon", &DecPomdpEnv::horizon)
      .def_property_readonly("metadata", [](const DecPomdpEnv&) {
        py::dict d;
        d["name"] = "macdec_dpomdp";
        d["render_modes"] = py::tuple();
        return d;
      })
      .def("observation_space", &DecPomdpEnv::observation_space, py::arg("agent"))
      .def("action_space", &DecPomdpEnv::action_space, py::arg("agent"))
      .def("reset", &DecPomdpEnv::reset, py::arg("seed") = py::none(), py::arg("options") = py::none())
      .def("step", &DecPomdpEnv::step, py::arg("actions"))
      .def("state", &DecPomdpEnv::state)
      .def("summary", &DecPomdpEnv::summary)
      .def("close", [](DecPomdpEnv&) {});
}

}  // namespace macdec_python
