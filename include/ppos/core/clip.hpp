#pragma once
/// @file
/// Clipping functions of PPO, PPO with rollback (PPORB) and PPO smoothed (PPOS), and the
/// clipped surrogate they share.
///
/// Every method maximises L(r, A) = min(r * A, F(r) * A) for a likelihood ratio
/// r = pi(a|s) / pi_old(a|s) and an advantage A, and differs only in F. Inside the clip
/// range (1-eps, 1+eps) all three have F(r) = r. Outside:
///
/// - PPO:   F = 1-eps below the range, 1+eps above it.
/// - PPORB: F = -alpha*r + (1+alpha)*(1-eps) below, -alpha*r + (1+alpha)*(1+eps) above.
/// - PPOS:  F = 1-eps - alpha*tanh(eps) - alpha*tanh(r-1) below,
///          F = 1+eps + alpha*tanh(eps) - alpha*tanh(r-1) above.
///
/// The PPOS form is the continuous one: the paper's printed equation swaps the two constants
/// between its branches, which would make F jump at both edges of the range.

#include <string>

namespace ppos::core {

/// Which clipping function the surrogate uses.
enum class ClipMethod { kPpo, kPporb, kPpos };

/// Parses "ppo", "pporb" or "ppos" (case-insensitive); throws std::invalid_argument otherwise.
ClipMethod parse_clip_method(const std::string& name);
/// Lower-case name of a method, as accepted by parse_clip_method().
std::string to_string(ClipMethod method);

/// The parameters of a clipping function.
struct ClipParams {
  ClipMethod method = ClipMethod::kPpos;
  double eps = 0.2;    ///< clip range: F(r) = r for |r - 1| < eps
  double alpha = 0.3;  ///< rollback coefficient (PPORB, PPOS); unused by PPO
};

/// PPO: F(r) = clamp(r, 1-eps, 1+eps).
double clip_ppo(double r, double eps);
/// PPORB: a line of slope -alpha outside the range.
double clip_pporb(double r, double eps, double alpha);
/// PPOS: slope -alpha*sech^2(r-1) outside the range; continuous and bounded.
double clip_ppos(double r, double eps, double alpha);

/// F(r) of the chosen method.
double clip_ratio(const ClipParams& p, double r);
/// dF/dr of the chosen method (one-sided from inside the range at the edges r = 1 +- eps).
double clip_ratio_slope(const ClipParams& p, double r);

/// The per-sample objective min(r*A, F(r)*A) (to be maximised).
double surrogate(const ClipParams& p, double r, double advantage);
/// d/dr of surrogate(): A where r*A is the smaller term, F'(r)*A where F(r)*A is.
double surrogate_slope(const ClipParams& p, double r, double advantage);

/// The paper's regression of the best PPOS alpha on the observation dimension |O|:
/// alpha(|O|) = 0.3333 * exp(-0.0048 * |O|). (The paper prints the fit with |O| and alpha
/// swapped; this is the form that reproduces its Table 2.)
double alpha_auto(int obs_dim);

/// Parses an alpha setting: "auto" gives alpha_auto(obs_dim), otherwise a finite number.
/// Throws std::invalid_argument naming the text when it is neither.
double parse_alpha(const std::string& text, int obs_dim);

}  // namespace ppos::core
