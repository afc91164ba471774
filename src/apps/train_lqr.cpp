// Trains PPO, PPORB or PPOS on the linear-quadratic regulator with the learning core alone
// (no simulator, no ROS) and compares the result with the Riccati optimum.
//
//   ppos_train_lqr [--method ppos] [--steps 200000] [--seed 0] [--alpha auto] [--checkpoint PATH]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "ppos/cli/command_line.hpp"
#include "ppos/core/checkpoint.hpp"
#include "ppos/core/linear_quadratic_regulator.hpp"

namespace {

/// Sets `key` of `config` from `flag`'s value, when given: PpoConfig's own check, the flag named.
void set_from(ppos::core::PpoConfig& config, const CLI::Option* flag, const std::string& key,
              const std::string& value) {
  if (flag->count() == 0) return;
  try {
    config.set(key, value);
  } catch (const std::invalid_argument& e) {
    throw ppos::cli::UsageError(flag->get_name() + ": " + e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ppos::core;
  PpoConfig config;
  config.num_envs = 8;
  config.rollout_steps = 256;
  config.repeat = 10;
  config.minibatch_size = 128;
  config.actor_hidden = {64};
  config.critic_hidden = {64};
  config.total_steps = 200000;
  std::string checkpoint;
  try {
    CLI::App app;
    app.description(
        "Trains PPO, PPORB or PPOS on the linear-quadratic regulator with the learning core "
        "alone\n(no simulator, no ROS) and compares the result with the Riccati optimum.");
    std::string method, steps, seed, alpha;
    const auto add = [&](const char* flag, std::string& target, const char* value,
                         const char* doc) {
      return app.add_option(flag, target, doc)
          ->type_name(value)
          ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    };
    const CLI::Option* method_flag = add("--method", method, "M", "ppo, pporb or ppos (ppos)");
    const CLI::Option* steps_flag = add("--steps", steps, "N", "environment steps (200000)");
    const CLI::Option* seed_flag = add("--seed", seed, "S", "the learner's seed (0)");
    const CLI::Option* alpha_flag =
        add("--alpha", alpha, "A", "auto (alpha(|O|) rule) or a number (auto)");
    add("--checkpoint", checkpoint, "PATH", "write the trained agent there (default: nowhere)");
    ppos::cli::set_up_help(app, "ppos_train_lqr [options]", 22, 100);
    const std::string help = ppos::cli::parse(app, argc, argv);
    if (!help.empty()) {
      std::fputs(help.c_str(), stdout);
      return 0;
    }
    set_from(config, method_flag, "method", method);
    set_from(config, steps_flag, "total_steps", steps);
    set_from(config, seed_flag, "seed", seed);
    set_from(config, alpha_flag, "alpha", alpha);
    PpoAgent agent(config, LinearQuadraticRegulator::kObsDim, LinearQuadraticRegulator::kActDim,
                   Vector::Constant(1, -5.0), Vector::Constant(1, 5.0));
    const double optimum = LinearQuadraticRegulator(0).optimal_expected_return();
    std::printf("ppos_train_lqr: %s (alpha %.4f), %ld steps, seed %llu; optimal return %.3f\n",
                to_string(config.method).c_str(), agent.alpha(), config.total_steps,
                static_cast<unsigned long long>(config.seed), optimum);
    std::printf("%8s %9s %10s %9s %8s %8s %10s\n", "update", "steps", "return", "entropy",
                "clipfrac", "max|r-1|", "steps/s");
    const auto start = std::chrono::steady_clock::now();
    train_on_lqr(agent, config.total_steps, [&](const UpdateStats& s, double mean_return) {
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (s.update_index % 10 == 0 || s.env_steps >= config.total_steps) {
        std::printf("%8ld %9ld %10.3f %9.4f %8.4f %8.4f %10.0f\n", s.update_index, s.env_steps,
                    mean_return, s.entropy, s.clip_fraction, s.max_ratio_deviation,
                    s.env_steps / seconds);
        std::fflush(stdout);
      }
    });
    const double learned = evaluate_on_lqr(agent, 200, 12345);
    std::printf(
        "deterministic policy: mean return %.3f over 200 episodes (optimum %.3f, %.1f%% of the "
        "optimal cost)\n",
        learned, optimum, 100.0 * learned / optimum);
    if (!checkpoint.empty()) {
      save_checkpoint(checkpoint, agent, {{"task", "LinearQuadraticRegulator"}});
      std::printf("checkpoint written to %s\n", checkpoint.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ppos_train_lqr: %s\n", e.what());
    return 1;
  }
  return 0;
}
