#include "ppos/analysis/first_test_episodes.hpp"

#include <limits>
#include <stdexcept>
#include <string>

#include "ppos/analysis/seed_statistics.hpp"

namespace ppos::analysis {

void keep_first_test_episodes(RunRecord& run, std::size_t episodes) {
  const std::string where = run.source + ": --test-episodes " + std::to_string(episodes) + ": ";
  if (episodes == 0) throw std::invalid_argument(where + "needs at least one episode");
  for (ppos::Evaluation& e : run.evaluations) {
    const std::size_t played = e.returns.size();
    if (played == episodes) continue;
    if (played < episodes) {
      throw std::invalid_argument(where + "evaluation " + std::to_string(e.epoch) + " has " +
                                  std::to_string(played) + " test episodes");
    }
    const std::string& policy = run.identity.test_policy;
    if (policy != "deterministic") {
      throw std::invalid_argument(
          where +
          (policy.empty()
               ? std::string("the run does not record which policy played its test episodes (its "
                             "run_info is older than the field test_policy)")
               : "its test episodes are " + policy +
                     ": they share one stream of action noise, so their first " +
                     std::to_string(episodes) + " are not what an evaluation of " +
                     std::to_string(episodes) + " plays"));
    }
    e.returns.resize(episodes);
    e.mean_return = mean(e.returns);
    e.std_return = population_std(e.returns);  // as PolicyEvaluator's summary: n denominator
    e.mean_length = std::numeric_limits<double>::quiet_NaN();
    e.episodes = static_cast<std::uint32_t>(episodes);
  }
}

}  // namespace ppos::analysis
