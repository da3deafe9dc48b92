#include "experiments/dpomdp/collect_evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include "experiments/controller_fingerprint.hpp"

namespace experiments::dpomdp {

namespace {

std::size_t sz(int v) { return static_cast<std::size_t>(v); }

}  // namespace

void check_controller_fits(const Model& model, const learning::JointController& controller) {
  if (static_cast<int>(controller.agents.size()) != model.agents())
    throw std::invalid_argument("the controller has " + std::to_string(controller.agents.size()) +
                                " agents, the problem " + std::to_string(model.agents()));
  learning::validate(controller);
  for (int n = 0; n < model.agents(); ++n) {
    const auto& c = controller.agents[sz(n)];
    if (c.observations() != model.observations(n) + 1 || c.actions() != model.actions(n))
      throw std::invalid_argument("agent " + std::to_string(n) + " of the controller has " +
                                  std::to_string(c.observations()) + " observations and " +
                                  std::to_string(c.actions()) + " actions; the problem needs " +
                                  std::to_string(model.observations(n) + 1) + " (|O_n| + 1, with 'start') and " +
                                  std::to_string(model.actions(n)));
  }
}

std::vector<learning::AgentSpec> agent_specs(const Model& model) {
  std::vector<learning::AgentSpec> out;
  for (int n = 0; n < model.agents(); ++n)
    out.push_back({model.agent_names[sz(n)], model.observations(n) + 1, model.actions(n)});
  return out;
}

ControllerAgent::Choice ControllerAgent::act(int observation, bool first) {
  const auto c = executor_.act(observation, std::span<const bool>{}, first);
  return {c.action, c.probability};
}

learning::JointController mixed_controller(const learning::JointController& controller, double mix) {
  if (!(mix >= 0.0 && mix <= 1.0)) throw std::invalid_argument("the mixture share must be in [0, 1]");
  learning::JointController out = controller;
  for (auto& c : out.agents) {
    const double u = (1.0 - mix) / c.actions();
    c.lambda0 = (c.lambda0 * mix).array() + u;
    c.lambda = (c.lambda * mix).array() + u;
  }
  return out;
}

learning::Dataset collect_dataset(const Model& model, const CollectOptions& options, engine::ThreadPool& pool) {
  if (options.horizon < 1) throw std::invalid_argument("the horizon must be at least 1");
  if (!(options.discount > 0.0 && options.discount <= 1.0))
    throw std::invalid_argument("a dataset's discount must be in (0, 1]");
  learning::JointController behaviour;
  if (options.policy == "mixed") {
    if (!options.controller) throw std::invalid_argument("the mixed policy needs a controller");
    check_controller_fits(model, *options.controller);
    behaviour = mixed_controller(*options.controller, options.mix);
  } else if (options.policy == "controller") {
    if (!options.controller) throw std::invalid_argument("the controller policy needs a controller");
    if (!(options.epsilon >= 0.0 && options.epsilon <= 1.0)) throw std::invalid_argument("epsilon must be in [0, 1]");
    check_controller_fits(model, *options.controller);
    behaviour = *options.controller;
  } else if (options.policy != "random") {
    throw std::invalid_argument("the policy must be random, mixed or controller, not '" + options.policy + "'");
  }
  const bool controlled = options.policy == "controller";
  learning::Dataset data;
  auto& h = data.header;
  h.scenario_name = model.name;
  h.scenario_hash = model.hash;
  h.behaviour_policy = options.policy == "mixed" ? "dpomdp mixed controller-uniform"
                       : controlled               ? "controller"
                                                  : "dpomdp uniform random";
  h.rho = options.policy == "mixed" ? options.mix : controlled ? 1.0 - options.epsilon : 0.0;
  if (controlled) {
    h.behaviour_controller = controller_fingerprint(*options.controller);
    h.behaviour_epsilon = options.epsilon;
  }
  h.seed = options.seed;
  h.program_version = MACDEC_VERSION;
  h.gamma = options.discount;
  h.agents = agent_specs(model);
  data.episodes.resize(options.episodes);
  const int N = model.agents();
  pool.parallel_for(options.episodes, [&](std::size_t i) {
    const std::uint64_t k = options.first_episode + i;
    std::vector<std::unique_ptr<models::dpomdp::AgentPolicy>> owned;
    std::vector<models::dpomdp::AgentPolicy*> policies;
    std::vector<engine::RandomStream> streams;
    for (int n = 0; n < N; ++n) {
      if (options.policy == "mixed") owned.push_back(std::make_unique<ControllerAgent>(behaviour.agents[sz(n)]));
      else if (controlled)
        owned.push_back(std::make_unique<ControllerAgent>(
            behaviour.agents[sz(n)], options.epsilon,
            engine::RandomStream(options.seed, {k, 2, static_cast<std::uint64_t>(n)})));
      else owned.push_back(std::make_unique<models::dpomdp::UniformPolicy>(model.actions(n)));
      policies.push_back(owned.back().get());
      streams.emplace_back(options.seed, std::initializer_list<std::uint64_t>{k, 1, static_cast<std::uint64_t>(n)});
    }
    engine::RandomStream world(options.seed, {k, 0});
    data.episodes[i] = models::dpomdp::run_episode(model, options.horizon, options.discount, policies, world, streams).log;
  });
  return data;
}

namespace {

// The joint controller running on the model, as a Markov chain over x = (s, joint node, joint
// observation), the point just before the joint action is drawn (docs/dpomdp.md, "Exact
// evaluation"). Holds the joint tables and builds rows of the transition matrix sparsely.
class JointChain {
 public:
  JointChain(const Model& model, const learning::JointController& controller) : model_(model), agents_(controller.agents) {
    N_ = model.agents();
    S_ = model.states();
    JA_ = model.joint_actions();
    JO_ = model.joint_observations();
    long long qj_long = 1;
    for (const auto& c : agents_) qj_long *= c.nodes();
    const long long n_long = qj_long * S_ * JO_;
    if (n_long > 200000)
      throw std::invalid_argument("exact evaluation: " + std::to_string(n_long) +
                                  " unknowns (|S| |Q| |JO|) is too many (> 200000)");
    if (static_cast<double>(qj_long) * static_cast<double>(qj_long) * JO_ > 5e7 ||
        static_cast<double>(qj_long) * JO_ * JA_ > 5e7)
      throw std::invalid_argument("exact evaluation: " + std::to_string(qj_long) +
                                  " joint controller nodes are too many for the node tables (|Q|^2 |JO| > 5e7)");
    QJ_ = static_cast<int>(qj_long);
    n_ = static_cast<int>(n_long);
    build_tables();
    row_ = Eigen::VectorXd::Zero(n_);
    marked_.assign(sz(n_), 0);
  }

  int size() const { return n_; }

  // r (expected reward of x's joint action) and P (x -> x') of the chain.
  void system(Eigen::VectorXd& r, Eigen::SparseMatrix<double, Eigen::RowMajor>& P) {
    r = Eigen::VectorXd::Zero(n_);
    std::vector<Eigen::Triplet<double>> triplets;
    for (int s = 0; s < S_; ++s)
      for (int q = 0; q < QJ_; ++q)
        for (int o = 0; o < JO_; ++o) {
          const int x = index(s, q, o);
          for (int a = 0; a < JA_; ++a) {
            const double p = pi_[(sz(q) * sz(JO_) + sz(o)) * sz(JA_) + sz(a)];
            if (p == 0.0) continue;
            r[x] += p * model_.reward(a, s);
            successors(s, q, a, p);
          }
          std::sort(touched_.begin(), touched_.end());  // a fixed order of the triplets
          for (int y : touched_)
            if (row_[y] != 0.0) triplets.emplace_back(x, y, row_[y]);
          clear();
        }
    P.resize(n_, n_);
    P.setFromTriplets(triplets.begin(), triplets.end());
  }

  // The value of the first step (q0 ~ mu, a0 ~ lambda0(q0)) plus discount times V at step 1.
  double first_step(const Eigen::VectorXd& V, double discount, bool last_step) {
    double value = 0.0;
    for (int s = 0; s < S_; ++s) {
      const double b = model_.start[s];
      if (b == 0.0) continue;
      for (int q = 0; q < QJ_; ++q) {
        if (mu_[sz(q)] == 0.0) continue;
        for (int a = 0; a < JA_; ++a) {
          const double p = b * mu_[sz(q)] * pi0_[sz(q) * sz(JA_) + sz(a)];
          if (p == 0.0) continue;
          successors(s, q, a, 1.0);
          std::sort(touched_.begin(), touched_.end());
          double next = 0.0;
          for (int y : touched_) next += row_[y] * V[y];
          clear();
          value += p * (model_.reward(a, s) + (last_step ? 0.0 : discount * next));
        }
      }
    }
    return value;
  }

 private:
  int index(int s, int q, int o) const { return (s * QJ_ + q) * JO_ + o; }

  void split_nodes(int q, std::vector<int>& c) const {
    for (int k = N_; k-- > 0;) {
      c[sz(k)] = q % agents_[sz(k)].nodes();
      q /= agents_[sz(k)].nodes();
    }
  }

  // pi[(q * JO + o) * JA + a] = prod_n lambda_n(q_n, o_n, a_n); pi0[q * JA + a]; mu[q];
  // D[(q * JO + o) * QJ + q'] = prod_n delta_n(q_n, o_n, q'_n).
  void build_tables() {
    pi_.assign(sz(QJ_) * sz(JO_) * sz(JA_), 0.0);
    pi0_.assign(sz(QJ_) * sz(JA_), 0.0);
    mu_.assign(sz(QJ_), 0.0);
    D_.assign(sz(QJ_) * sz(JO_) * sz(QJ_), 0.0);
    std::vector<int> qc(sz(N_)), qc2(sz(N_)), oc(sz(N_)), ac(sz(N_));
    for (int q = 0; q < QJ_; ++q) {
      split_nodes(q, qc);
      double m = 1.0;
      for (int k = 0; k < N_; ++k) m *= agents_[sz(k)].mu[qc[sz(k)]];
      mu_[sz(q)] = m;
      for (int a = 0; a < JA_; ++a) {
        model_.split_joint_action(a, ac);
        double p = 1.0;
        for (int k = 0; k < N_; ++k) p *= agents_[sz(k)].lambda0(qc[sz(k)], ac[sz(k)]);
        pi0_[sz(q) * sz(JA_) + sz(a)] = p;
      }
      for (int o = 0; o < JO_; ++o) {
        model_.split_joint_observation(o, oc);
        for (int a = 0; a < JA_; ++a) {
          model_.split_joint_action(a, ac);
          double p = 1.0;
          for (int k = 0; k < N_; ++k) p *= agents_[sz(k)].lambda_at(qc[sz(k)], oc[sz(k)], ac[sz(k)]);
          pi_[(sz(q) * sz(JO_) + sz(o)) * sz(JA_) + sz(a)] = p;
        }
        for (int q2 = 0; q2 < QJ_; ++q2) {
          split_nodes(q2, qc2);
          double p = 1.0;
          for (int k = 0; k < N_; ++k) p *= agents_[sz(k)].delta_at(qc[sz(k)], oc[sz(k)], qc2[sz(k)]);
          D_[(sz(q) * sz(JO_) + sz(o)) * sz(QJ_) + sz(q2)] = p;
        }
      }
    }
  }

  // A sparse accumulator: row[y] for the y in `touched` only, so that building a row costs its
  // number of successors, not n.
  void add(int y, double w) {
    if (!marked_[sz(y)]) {
      marked_[sz(y)] = 1;
      touched_.push_back(y);
    }
    row_[y] += w;
  }
  void clear() {
    for (int y : touched_) {
      row_[y] = 0.0;
      marked_[sz(y)] = 0;
    }
    touched_.clear();
  }
  // Adds w * sum_{s', o'} T O sum_{q'} D(q' | q, o') e_{x'} into `row` for joint action a from (s, q).
  void successors(int s, int q, int a, double w) {
    const auto& T = model_.transition[sz(a)];
    const auto& O = model_.observation[sz(a)];
    for (int s2 = 0; s2 < S_; ++s2) {
      const double t = T(s, s2);
      if (t == 0.0) continue;
      for (int o2 = 0; o2 < JO_; ++o2) {
        const double wo = w * t * O(s2, o2);
        if (wo == 0.0) continue;
        const double* d = &D_[(sz(q) * sz(JO_) + sz(o2)) * sz(QJ_)];
        for (int q2 = 0; q2 < QJ_; ++q2)
          if (d[q2] != 0.0) add(index(s2, q2, o2), wo * d[q2]);
      }
    }
  }

  const Model& model_;
  const std::vector<learning::Controller>& agents_;
  int N_ = 0, S_ = 0, JA_ = 0, JO_ = 0, QJ_ = 0, n_ = 0;
  std::vector<double> pi_, pi0_, mu_, D_;
  Eigen::VectorXd row_;
  std::vector<char> marked_;
  std::vector<int> touched_;
};

// (I - discount P) V = r: dense LU up to `dense_limit` unknowns, SparseLU beyond.
Eigen::VectorXd solve_infinite(const Eigen::SparseMatrix<double, Eigen::RowMajor>& P, const Eigen::VectorXd& r,
                               double discount, std::size_t dense_limit, bool& sparse) {
  const auto n = P.rows();
  sparse = static_cast<std::size_t>(n) > dense_limit;
  if (!sparse) {
    Eigen::MatrixXd A = -discount * Eigen::MatrixXd(P);
    A.diagonal().array() += 1.0;
    return A.partialPivLu().solve(r);
  }
  Eigen::SparseMatrix<double> A = -discount * Eigen::SparseMatrix<double>(P);
  Eigen::SparseMatrix<double> I(n, n);
  I.setIdentity();
  A += I;
  A.makeCompressed();
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success) throw std::runtime_error("exact evaluation: SparseLU failed to factorize");
  return lu.solve(r);
}

}  // namespace

ExactValue exact_value(const Model& model, const learning::JointController& controller, double discount, int horizon,
                       std::size_t dense_limit) {
  check_controller_fits(model, controller);
  if (horizon < 0) throw std::invalid_argument("the horizon must be >= 0 (0 = infinite)");
  if (!(discount > 0.0 && discount <= 1.0)) throw std::invalid_argument("the discount must be in (0, 1]");
  if (horizon == 0 && !(discount < 1.0)) throw std::invalid_argument("an infinite horizon needs a discount < 1");
  JointChain chain(model, controller);
  Eigen::VectorXd r;
  Eigen::SparseMatrix<double, Eigen::RowMajor> P;
  chain.system(r, P);

  ExactValue out;
  out.horizon = horizon;
  out.discount = discount;
  out.system_size = sz(chain.size());
  // V = the value of the steps that remain after the first one, at the point x of step 1.
  Eigen::VectorXd V = Eigen::VectorXd::Zero(chain.size());
  if (horizon == 0) V = solve_infinite(P, r, discount, dense_limit, out.sparse);
  else
    for (int k = 1; k < horizon; ++k) V = r + discount * (P * V);
  out.value = chain.first_step(V, discount, horizon == 1);
  return out;
}

Statistic on_policy_value(const Model& model, const learning::JointController& controller, double discount,
                          int horizon, std::size_t episodes, std::uint64_t seed, engine::ThreadPool& pool) {
  check_controller_fits(model, controller);
  if (horizon < 1) throw std::invalid_argument("on-policy episodes need a horizon >= 1");
  if (episodes == 0) throw std::invalid_argument("on-policy evaluation needs at least one episode");
  std::vector<double> returns(episodes);
  const int N = model.agents();
  pool.parallel_for(episodes, [&](std::size_t k) {
    std::vector<std::unique_ptr<models::dpomdp::AgentPolicy>> owned;
    std::vector<models::dpomdp::AgentPolicy*> policies;
    std::vector<engine::RandomStream> streams;
    for (int a = 0; a < N; ++a) {
      owned.push_back(std::make_unique<ControllerAgent>(controller.agents[sz(a)]));
      policies.push_back(owned.back().get());
      streams.emplace_back(seed, std::initializer_list<std::uint64_t>{k, 1, static_cast<std::uint64_t>(a)});
    }
    engine::RandomStream world(seed, {k, 0});
    returns[k] = models::dpomdp::run_episode(model, horizon, discount, policies, world, streams).discounted_return;
  });
  return summarize(returns);
}

int truncation_horizon(const Model& model, double discount) {
  if (!(discount > 0.0 && discount < 1.0)) throw std::invalid_argument("truncation needs a discount in (0, 1)");
  double rmax = model.reward.cwiseAbs().maxCoeff();
  for (double x : model.reward_full) rmax = std::max(rmax, std::abs(x));
  if (rmax == 0.0) return 1;
  const double h = std::ceil(std::log(1e-9 * (1.0 - discount) / rmax) / std::log(discount));
  return static_cast<int>(std::clamp(h, 1.0, 100000.0));
}

}  // namespace experiments::dpomdp
