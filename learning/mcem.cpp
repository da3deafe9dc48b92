#include "learning/mcem.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "learning/e_step.hpp"
#include "learning/forward.hpp"
#include "learning/log_sum.hpp"
#include "learning/m_step.hpp"
#include "learning/off_policy.hpp"

namespace learning {

namespace {

std::size_t sz(int v) { return static_cast<std::size_t>(v); }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Masks `row` to `mask` (null: all valid) and renormalizes into `out`; uniform over the mask if
// no mass is left (the executor's projection).
void projected(const double* row, const std::uint8_t* mask, int size, double* out) {
  double sum = 0.0;
  int valid = 0;
  for (int m = 0; m < size; ++m) {
    const bool ok = mask == nullptr || mask[m];
    out[m] = ok ? row[m] : 0.0;
    sum += out[m];
    valid += ok ? 1 : 0;
  }
  for (int m = 0; m < size; ++m) {
    const bool ok = mask == nullptr || mask[m];
    out[m] = sum > 0.0 ? out[m] / sum : (ok ? 1.0 / valid : 0.0);
  }
}

bool same_bits(const JointController& a, const JointController& b) {
  if (a.agents.size() != b.agents.size()) return false;
  auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), sizeof(double) * static_cast<std::size_t>(x.size())) == 0;
  };
  for (std::size_t n = 0; n < a.agents.size(); ++n) {
    const Controller &x = a.agents[n], &y = b.agents[n];
    if (!(x.shape == y.shape) || !same(x.mu, y.mu) || !same(x.lambda0, y.lambda0) || !same(x.delta, y.delta) ||
        !same(x.lambda, y.lambda))
      return false;
  }
  return true;
}

}  // namespace

void validate(const McemSettings& s) {
  auto bad = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("mcem: " + field + " must be " + what);
  };
  if (s.nodes < 1) bad("nodes", ">= 1, got " + std::to_string(s.nodes));
  if (s.iterations < 0) bad("iterations", ">= 0, got " + std::to_string(s.iterations));
  if (s.episodes_per_iteration < 1) bad("episodes_per_iteration", ">= 1");
  if (!(s.epsilon >= 0.0 && s.epsilon <= 1.0)) bad("epsilon", "in [0, 1], got " + std::to_string(s.epsilon));
  if (s.em_steps < 1) bad("em_steps", ">= 1, got " + std::to_string(s.em_steps));
  if (s.validation_episodes < 1) bad("validation_episodes", ">= 1");
  if (!(s.noise >= 0.0 && s.noise <= 1.0)) bad("noise", "in [0, 1], got " + std::to_string(s.noise));
  if (s.e_step_chunks < 1) bad("e_step_chunks", ">= 1");
  if (s.e_step_min_chunk_episodes < 1) bad("e_step_min_chunk_episodes", ">= 1");
}

McemSeeds mcem_seeds(std::uint64_t simulation_seed, int iteration) {
  const auto i = static_cast<std::uint64_t>(iteration);
  const std::uint64_t collection[] = {i, 1}, validation[] = {i, 2};
  return {engine::derive_seed(simulation_seed, collection), engine::derive_seed(simulation_seed, validation)};
}

engine::RandomStream mcem_start_stream(std::uint64_t simulation_seed) { return engine::RandomStream(simulation_seed, {0, 0}); }

JointController mcem_start(const JointController& init, int nodes, double noise,
                           std::span<const ActionRestriction> restrictions, engine::RandomStream& stream) {
  if (nodes < 1) throw std::invalid_argument("mcem start: nodes must be >= 1");
  if (!(noise >= 0.0 && noise <= 1.0)) throw std::invalid_argument("mcem start: noise must be in [0, 1]");
  if (!restrictions.empty() && restrictions.size() != init.agents.size())
    throw std::invalid_argument("mcem start: " + std::to_string(restrictions.size()) + " restrictions for " +
                                std::to_string(init.agents.size()) + " agents");
  validate(init);
  std::vector<ControllerShape> shapes;
  for (const auto& c : init.agents) {
    if (c.nodes() != nodes && c.nodes() != 1)
      throw std::invalid_argument("mcem start: the init controller has " + std::to_string(c.nodes()) +
                                  " nodes; it needs 1 or " + std::to_string(nodes));
    shapes.push_back({nodes, c.observations(), c.actions()});
  }
  // The Dirichlet draws (mu, lambda0, delta, lambda rows over the valid sets), then the mixing.
  JointController out = sample_restricted_joint_controller(shapes, restrictions, stream);
  out.scenario_hash = init.scenario_hash;
  out.agent_types = init.agent_types;
  for (std::size_t n = 0; n < init.agents.size(); ++n) {
    const Controller& from = init.agents[n];
    Controller& c = out.agents[n];
    const int M = c.actions();
    const ActionRestriction* r = restrictions.empty() ? nullptr : &restrictions[n];
    std::vector<double> row(sz(M));
    for (int q = 0; q < nodes; ++q) {
      const int src = from.nodes() == nodes ? q : 0;
      projected(from.lambda0.row(src).data(), r ? r->lambda0.data() : nullptr, M, row.data());
      for (int m = 0; m < M; ++m) c.lambda0(q, m) = (1.0 - noise) * row[sz(m)] + noise * c.lambda0(q, m);
      for (int o = 0; o < c.observations(); ++o) {
        projected(from.lambda_block(o).row(src).data(),
                  r ? r->lambda.data() + sz(o) * sz(M) : nullptr, M, row.data());
        for (int m = 0; m < M; ++m) {
          double& x = c.lambda_at(q, o, m);
          x = (1.0 - noise) * row[sz(m)] + noise * x;
        }
      }
    }
  }
  return out;
}

double objective_ess(const LearningData& d, const JointController& controller) {
  check_compatible(d, controller);
  const auto N = sz(d.agents);
  detail::ForwardScratch scratch(d, controller);
  std::vector<std::vector<double>> log_l(N, std::vector<double>(std::max<std::size_t>(1, d.max_agent_decisions)));
  detail::LogSum sum, squares;
  for (std::size_t k = 0; k < d.episodes; ++k) {
    for (std::size_t n = 0; n < N; ++n) {
      detail::forward(controller.agents[n], detail::decisions_of(d, k, n), scratch.alpha, scratch.scale, log_l[n]);
    }
    detail::LogSum episode;  // log F_k
    for (std::size_t e = d.epoch_begin[k]; e < d.epoch_begin[k + 1]; ++e) {
      double term = d.log_rt[e];
      for (std::size_t n = 0; n < N; ++n) {
        const int j = d.last[e * N + n];
        if (j >= 0) term += log_l[n][sz(j)];
      }
      if (!std::isnan(term)) episode.add(term);
    }
    const double f = episode.log();
    sum.add(f);
    if (f != detail::kNegInf) squares.add(2.0 * f);
  }
  if (sum.log() == detail::kNegInf) return 0.0;
  return std::exp(2.0 * sum.log() - squares.log());
}

McemResult run_mcem(const JointController& init, std::span<const ActionRestriction> restrictions,
                    const EpisodeSource& source, const McemSettings& settings, std::uint64_t simulation_seed,
                    engine::ThreadPool& pool, const std::function<void(const McemIteration&)>& on_iteration) {
  validate(settings);
  McemResult result;
  {
    engine::RandomStream stream = mcem_start_stream(simulation_seed);
    result.start = mcem_start(init, settings.nodes, settings.noise, restrictions, stream);
  }
  JointController theta = result.start;
  std::vector<ControllerShape> shapes;
  for (const auto& c : theta.agents) shapes.push_back(c.shape);
  for (int i = 0; i < settings.iterations; ++i) {
    McemIteration log;
    log.iteration = i;
    const McemSeeds seeds = mcem_seeds(simulation_seed, i);
    // 1. Episodes of theta_i, E-mixed.
    auto t0 = std::chrono::steady_clock::now();
    const Dataset collected = source.run(theta, settings.epsilon, seeds.collection, settings.episodes_per_iteration, pool);
    result.simulated_episodes += collected.episodes.size();
    log.simulation_seconds = seconds_since(t0);
    // 2. em_steps PoEM updates on those episodes only.
    t0 = std::chrono::steady_clock::now();
    const LearningData data = prepare(collected);
    JointController candidate = theta;
    {
      EStep e_step(data, shapes, settings.e_step_chunks, settings.e_step_min_chunk_episodes);
      for (int s = 0;; ++s) {
        const ExpectedCounts& counts = e_step.run(candidate, pool);
        log.log_objective.push_back(counts.log_objective);
        if (s == settings.em_steps || counts.log_objective == ExpectedCounts::kNoTerms) break;  // kNoTerms: nothing to learn
        m_step(counts, data, candidate);
      }
    }
    log.objective_ess = objective_ess(data, candidate);
    log.weight_ess = evaluate_off_policy(data, candidate).effective_sample_size;
    log.em_seconds = seconds_since(t0);
    // 3. Both on the same validation seeds (E = 0); an unchanged candidate is not run again.
    t0 = std::chrono::steady_clock::now();
    const ReturnStatistic current = mean_return(source.run(theta, 0.0, seeds.validation, settings.validation_episodes, pool));
    result.simulated_episodes += settings.validation_episodes;
    ReturnStatistic proposed = current;
    if (!same_bits(candidate, theta)) {
      proposed = mean_return(source.run(candidate, 0.0, seeds.validation, settings.validation_episodes, pool));
      result.simulated_episodes += settings.validation_episodes;
    }
    log.validation_seconds = seconds_since(t0);
    log.current_value = current.mean;
    log.current_se = current.se;
    log.candidate_value = proposed.mean;
    log.candidate_se = proposed.se;
    log.accepted = proposed.mean > current.mean;
    if (log.accepted) {
      theta = std::move(candidate);
      ++result.accepted;
    }
    log.simulated_episodes = result.simulated_episodes;
    if (on_iteration) on_iteration(log);
    result.iterations.push_back(std::move(log));
  }
  result.controller = std::move(theta);
  return result;
}

}  // namespace learning
