#pragma once
/// @file
/// The `alpha` setting as a user gives it (`default`, `auto` or a number) turned into the
/// learner's: the same rule for the trainer node's parameter and ppos_train's flag.

#include <string>

#include "ppos/core/ppo_config.hpp"

namespace ppos::training {

/// Sets config.alpha from `setting`: "default" stands for the task config's `alpha_ppos`
/// (PPO and PPOS; "auto" when empty) or `alpha_pporb` (PPORB; "0.3", the PPORB authors', when
/// empty); "auto" and numbers are taken as they are. Throws std::invalid_argument starting with
/// `what` (e.g. "parameter '/ppos_trainer/alpha'") when the result is not a finite number >= 0
/// for `obs_dim` observations.
void apply_alpha_setting(core::PpoConfig& config, const std::string& setting,
                         const std::string& alpha_ppos, const std::string& alpha_pporb, int obs_dim,
                         const std::string& what);

}  // namespace ppos::training
