#include "ppos/training/alpha_setting.hpp"

#include <cmath>
#include <stdexcept>

namespace ppos::training {

void apply_alpha_setting(core::PpoConfig& config, const std::string& setting,
                         const std::string& alpha_ppos, const std::string& alpha_pporb, int obs_dim,
                         const std::string& what) {
  std::string alpha = setting;
  if (alpha == "default") {
    // The task's Table 2 value for PPOS, the PPORB authors' 0.3 for PPORB.
    if (config.method == core::ClipMethod::kPporb) {
      alpha = alpha_pporb.empty() ? "0.3" : alpha_pporb;
    } else {
      alpha = alpha_ppos.empty() ? "auto" : alpha_ppos;
    }
  }
  config.set("alpha", alpha);
  const double resolved = config.resolved_alpha(obs_dim);
  if (!std::isfinite(resolved) || resolved < 0.0) {
    throw std::invalid_argument(what + " (" + setting +
                                "): alpha must be a finite number >= 0, got " + alpha);
  }
}

}  // namespace ppos::training
