// The module aeroblocks_pagmo_ga: island genetic algorithm on pagmo2's sga, behind the plain
// interface of analysis/genetic_algorithm.h. Links pagmo; nothing else in aeroblocks does.
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/batch_evaluators/thread_bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/threading.hpp>

#include <algorithm>
#include <atomic>
#include <memory>
#include <exception>
#include <limits>
#include <thread>

#include "analysis/genetic_algorithm.h"

namespace aeroblocks::analysis {
namespace {

// The pagmo user-defined problem: minimize the fitness over the box |x| <= bound.
struct BoxProblem {
  const GaProblem* problem = nullptr;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return {problem->fitness(x)}; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const auto n = static_cast<std::size_t>(problem->dimension);
    return {pagmo::vector_double(n, -problem->bound), pagmo::vector_double(n, problem->bound)};
  }
  // The fitness is thread safe (GaProblem's contract).
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::constant; }
  std::string get_name() const { return "aeroblocks GaProblem"; }
};

// Runs fn(i) for i in [0, n) on at most `threads` threads; each i is independent.
template <class Fn>
void parallel_for(int n, int threads, const Fn& fn) {
  if (threads <= 1 || n <= 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n));
  for (int begin = 0; begin < n; begin += threads) {
    std::vector<std::thread> pool;
    for (int i = begin; i < std::min(n, begin + threads); ++i)
      pool.emplace_back([&, i] {
        try {
          fn(i);
        } catch (...) {
          errors[static_cast<std::size_t>(i)] = std::current_exception();
        }
      });
    for (auto& t : pool) t.join();
  }
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

unsigned island_seed(unsigned seed, int island) { return seed * 7919u + 104729u * static_cast<unsigned>(island + 1); }

void run(const GaProblem& problem, const GaOptions& options, GaOutcome& outcome) {
  const int islands = options.islands;
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, islands);

  pagmo::problem box{BoxProblem{&problem}};
  std::vector<pagmo::population> populations(static_cast<std::size_t>(islands));
  std::vector<pagmo::algorithm> algorithms;
  for (int i = 0; i < islands; ++i) {
    // Real-coded GA: tournament selection, simulated binary crossover, Gaussian mutation
    // (sigma = 10% of the bounds), elitist reinsertion.
    algorithms.emplace_back(pagmo::sga(1u, 0.9, 10.0, 0.25, 0.1, 2u, "sbx", "gaussian", "tournament", island_seed(options.seed, i) + 1u));
  }
  parallel_for(islands, threads, [&](int i) {
    const int size = options.population / islands + (i < options.population % islands ? 1 : 0);
    populations[static_cast<std::size_t>(i)] =
        pagmo::population(box, static_cast<pagmo::population::size_type>(size), island_seed(options.seed, i));
  });

  auto best_of = [&](int& island, std::size_t& index) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < islands; ++i) {
      const auto& pop = populations[static_cast<std::size_t>(i)];
      const auto b = pop.best_idx();
      if (pop.get_f()[b][0] < best) best = pop.get_f()[b][0], island = i, index = b;
    }
    return best;
  };

  for (int generation = 1; generation <= options.generations; ++generation) {
    parallel_for(islands, threads, [&](int i) {
      populations[static_cast<std::size_t>(i)] = algorithms[static_cast<std::size_t>(i)].evolve(populations[static_cast<std::size_t>(i)]);
    });
    if (islands > 1 && generation % options.migration_interval == 0 && generation < options.generations) {
      // Ring migration, synchronous: island i's best replaces island i+1's worst.
      std::vector<pagmo::vector_double> xs, fs;
      for (const auto& pop : populations) {
        const auto b = pop.best_idx();
        xs.push_back(pop.get_x()[b]);
        fs.push_back(pop.get_f()[b]);
      }
      for (int i = 0; i < islands; ++i) {
        auto& next = populations[static_cast<std::size_t>((i + 1) % islands)];
        next.set_xf(next.worst_idx(), xs[static_cast<std::size_t>(i)], fs[static_cast<std::size_t>(i)]);
      }
    }
    int island = 0;
    std::size_t index = 0;
    const double best = best_of(island, index);
    outcome.best_by_generation.push_back(best);
    if (options.progress) options.progress(generation, best);
  }
  int island = 0;
  std::size_t index = 0;
  outcome.best_f = best_of(island, index);
  outcome.best_x = populations[static_cast<std::size_t>(island)].get_x()[index];
  for (const auto& pop : populations) outcome.evaluations += static_cast<long>(pop.get_problem().get_fevals());
}

// The multi-objective problem: minimize every objective over the box.
struct MoBoxProblem {
  const MoProblem* problem = nullptr;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return problem->objectives(x); }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {problem->lower, problem->upper}; }
  pagmo::vector_double::size_type get_nobj() const { return static_cast<pagmo::vector_double::size_type>(problem->num_objectives); }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::constant; }
  std::string get_name() const { return "aeroblocks MoProblem"; }
};

// A batch evaluator on a fixed number of plain threads (pagmo's thread_bfe takes all of TBB's):
// each x is evaluated independently and stored at its own index, so the result does not
// depend on the threads.
struct FixedThreadsBfe {
  int threads = 1;
  std::shared_ptr<std::atomic<long>> evaluations = std::make_shared<std::atomic<long>>(0);
  pagmo::vector_double operator()(const pagmo::problem& p, const pagmo::vector_double& xs) const {
    const auto dim = p.get_nx(), nobj = p.get_nf();
    const int n = static_cast<int>(xs.size() / dim);
    *evaluations += n;
    pagmo::vector_double fs(static_cast<std::size_t>(n) * nobj);
    const auto* udp = p.extract<MoBoxProblem>();
    if (udp->problem->batch) {
      pagmo::vector_double fs_batch = udp->problem->batch(xs, n);
      if (fs_batch.size() != fs.size()) throw std::logic_error("the batch evaluation returned the wrong number of objectives");
      return fs_batch;
    }
    const int used = std::max(1, std::min(threads, n));
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(used));
    auto work = [&](int t) {
      try {
        for (int i = t; i < n; i += used) {
          const pagmo::vector_double x(xs.begin() + static_cast<std::ptrdiff_t>(i * dim), xs.begin() + static_cast<std::ptrdiff_t>((i + 1) * dim));
          const auto f = udp->fitness(x);
          std::copy(f.begin(), f.end(), fs.begin() + static_cast<std::ptrdiff_t>(i * nobj));
        }
      } catch (...) {
        errors[static_cast<std::size_t>(t)] = std::current_exception();
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < used; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& t : pool) t.join();
    for (auto& e : errors)
      if (e) std::rethrow_exception(e);
    return fs;
  }
  std::string get_name() const { return "aeroblocks fixed-threads bfe"; }
};

void evolve_nsga2(const MoProblem& problem, const MoOptions& options, MoOutcome& outcome) {
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  pagmo::problem box{MoBoxProblem{&problem}};
  const FixedThreadsBfe bfe{threads};
  // The initial population through the same batch evaluator (pagmo's constructor taking a bfe).
  pagmo::population pop(box, pagmo::bfe{bfe}, static_cast<pagmo::population::size_type>(options.population), options.seed);
  // Crossover 0.9 (SBX, eta 10), mutation probability 1/dimension (polynomial, eta 20).
  const double mutation = 1.0 / static_cast<double>(problem.lower.size());
  pagmo::nsga2 one_generation(1u, 0.9, 10.0, mutation, 20.0, options.seed + 1u);
  one_generation.set_bfe(pagmo::bfe{bfe});
  pagmo::algorithm algorithm{one_generation};
  for (int generation = 1; generation <= options.generations; ++generation) {
    pop = algorithm.evolve(pop);
    if (options.progress) options.progress(generation);
  }
  for (std::size_t i = 0; i < pop.size(); ++i) {
    outcome.x.push_back(pop.get_x()[i]);
    outcome.f.push_back(pop.get_f()[i]);
  }
  outcome.evaluations = bfe.evaluations->load();
}

}  // namespace
}  // namespace aeroblocks::analysis

extern "C" void aeroblocks_run_genetic_algorithm(const aeroblocks::analysis::GaProblem* problem,
                                                 const aeroblocks::analysis::GaOptions* options,
                                                 aeroblocks::analysis::GaOutcome* outcome) {
  // Exceptions (pagmo's, or a fitness that throws) are reported, not thrown across dlopen.
  try {
    aeroblocks::analysis::run(*problem, *options, *outcome);
  } catch (const std::exception& e) {
    outcome->error = e.what();
  } catch (...) {
    outcome->error = "unknown exception";
  }
}

extern "C" void aeroblocks_run_nsga2(const aeroblocks::analysis::MoProblem* problem,
                                     const aeroblocks::analysis::MoOptions* options,
                                     aeroblocks::analysis::MoOutcome* outcome) {
  try {
    aeroblocks::analysis::evolve_nsga2(*problem, *options, *outcome);
  } catch (const std::exception& e) {
    outcome->error = e.what();
  } catch (...) {
    outcome->error = "unknown exception";
  }
}
