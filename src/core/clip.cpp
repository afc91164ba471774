#include "ppos/core/clip.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

namespace ppos::core {

ClipMethod parse_clip_method(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "ppo") return ClipMethod::kPpo;
  if (lower == "pporb") return ClipMethod::kPporb;
  if (lower == "ppos") return ClipMethod::kPpos;
  throw std::invalid_argument("unknown method '" + name + "' (expected ppo, pporb or ppos)");
}

std::string to_string(ClipMethod method) {
  switch (method) {
    case ClipMethod::kPpo:
      return "ppo";
    case ClipMethod::kPporb:
      return "pporb";
    case ClipMethod::kPpos:
      return "ppos";
  }
  return "unknown";
}

double clip_ppo(double r, double eps) {
  return std::clamp(r, 1.0 - eps, 1.0 + eps);
}

double clip_pporb(double r, double eps, double alpha) {
  if (r <= 1.0 - eps) return -alpha * r + (1.0 + alpha) * (1.0 - eps);
  if (r >= 1.0 + eps) return -alpha * r + (1.0 + alpha) * (1.0 + eps);
  return r;
}

double clip_ppos(double r, double eps, double alpha) {
  if (r <= 1.0 - eps) return 1.0 - eps - alpha * std::tanh(eps) - alpha * std::tanh(r - 1.0);
  if (r >= 1.0 + eps) return 1.0 + eps + alpha * std::tanh(eps) - alpha * std::tanh(r - 1.0);
  return r;
}

double clip_ratio(const ClipParams& p, double r) {
  switch (p.method) {
    case ClipMethod::kPpo:
      return clip_ppo(r, p.eps);
    case ClipMethod::kPporb:
      return clip_pporb(r, p.eps, p.alpha);
    case ClipMethod::kPpos:
      return clip_ppos(r, p.eps, p.alpha);
  }
  return r;
}

double clip_ratio_slope(const ClipParams& p, double r) {
  const bool outside = r < 1.0 - p.eps || r > 1.0 + p.eps;
  if (!outside) return 1.0;
  switch (p.method) {
    case ClipMethod::kPpo:
      return 0.0;
    case ClipMethod::kPporb:
      return -p.alpha;
    case ClipMethod::kPpos: {
      const double t = std::tanh(r - 1.0);
      return -p.alpha * (1.0 - t * t);  // -alpha * sech^2(r - 1)
    }
  }
  return 1.0;
}

double surrogate(const ClipParams& p, double r, double advantage) {
  return std::min(r * advantage, clip_ratio(p, r) * advantage);
}

double surrogate_slope(const ClipParams& p, double r, double advantage) {
  // Ties (inside the range, where F(r) = r) have the same slope A either way.
  if (r * advantage <= clip_ratio(p, r) * advantage) return advantage;
  return clip_ratio_slope(p, r) * advantage;
}

double alpha_auto(int obs_dim) {
  return 0.3333 * std::exp(-0.0048 * static_cast<double>(obs_dim));
}

double parse_alpha(const std::string& text, int obs_dim) {
  if (text == "auto") return alpha_auto(obs_dim);
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value)) {
    throw std::invalid_argument("alpha must be a number or 'auto', got '" + text + "'");
  }
  return value;
}

}  // namespace ppos::core
