#include "ppos/analysis/first_test_episodes.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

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
    if (run.test_policy != "deterministic") {
      throw std::invalid_argument(
          where +
          (run.test_policy.empty()
               ? std::string("the run does not record which policy played its test episodes (a "
                             "bag does not; its progress file does)")
               : "its test episodes are " + run.test_policy +
                     ": they share one stream of action noise, so their first " +
                     std::to_string(episodes) + " are not what an evaluation of " +
                     std::to_string(episodes) + " plays"));
    }
    e.returns.resize(episodes);
    double sum = 0.0;
    for (double r : e.returns) sum += r;
    const double count = static_cast<double>(episodes);
    e.mean_return = sum / count;
    double squares = 0.0;
    for (double r : e.returns) squares += (r - e.mean_return) * (r - e.mean_return);
    e.std_return = std::sqrt(squares / count);
    e.mean_length = std::numeric_limits<double>::quiet_NaN();
    e.episodes = static_cast<std::uint32_t>(episodes);
  }
}

}  // namespace ppos::analysis
