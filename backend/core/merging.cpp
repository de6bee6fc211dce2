#include "core/merging.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/em.hpp"
#include "core/gaussian.hpp"
#include "core/linalg.hpp"
#include "core/rls.hpp"

namespace wsmoe {
namespace {

constexpr double kMinWeight = 1e-8;  // statistics lighter than this are none (em.hpp's keep rule)

/// Σ h ‖y − βᵀx̃‖² of the points behind `s` for the line β (x̃ = [x; 1]), from the statistics alone.
double residual_of(const ExpertStatistics& s, const Matrix& beta) {
  const Matrix gamma = beta_to_centred(beta, s.centre);
  return std::max(s.target_energy - 2.0 * (gamma.transpose() * s.cross).trace() +
                      (gamma.transpose() * s.gram * gamma).trace(),
                  0.0);
}

/// Σ h ‖y − β̂ᵀz‖² of the weighted least squares line of `s` (the best any one line does on its points).
double least_squares_residual(const ExpertStatistics& s) {
  const Matrix beta_centred = solve_spd(s.gram, s.cross);
  return std::max(s.target_energy - (beta_centred.transpose() * s.cross).trace(), 0.0);
}

/// q with P(χ²_dof > q) = level, by bisection on log_chi2_survival (gaussian.hpp) to a relative 1e-12.
double chi2_quantile(double dof, double level) {
  const double log_level = std::log(level);
  double lo = 0.0, hi = dof + 10.0 * std::sqrt(2.0 * dof) + 100.0;  // far beyond any level in (1e-300, 1)
  while (log_chi2_survival(hi, static_cast<int>(dof)) > log_level) hi *= 2.0;
  while (hi - lo > 1e-12 * hi) {
    const double mid = 0.5 * (lo + hi);
    (log_chi2_survival(mid, static_cast<int>(dof)) > log_level ? lo : hi) = mid;
  }
  return hi;
}

Gaussian moment_matched(const Gaussian& a, double na, const Gaussian& b, double nb) {
  const double n = na + nb;
  const Vector mean = (na * a.mean() + nb * b.mean()) / n;
  const Vector da = a.mean() - mean, db = b.mean() - mean;
  const Matrix covariance =
      (na * (a.covariance() + da * da.transpose()) + nb * (b.covariance() + db * db.transpose())) / n;
  return Gaussian(mean, covariance);
}

/// The expert's index of the nearest other gate mean under its own gate's metric; −1 when there is none.
int nearest_neighbour(const Model& model, int k, const std::vector<bool>& eligible) {
  int best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  const Gaussian& gate = model.expert(k).gate;
  for (int j = 0; j < model.size(); ++j) {
    if (j == k || !eligible[static_cast<std::size_t>(j)]) continue;
    const double distance = gate.mahalanobis2(model.expert(j).gate.mean());
    if (distance < best_distance) best_distance = distance, best = j;
  }
  return best;
}

/// The gate and line a and b merge into: the moment-matched gate, and the line of s_a + s_b along the
/// directions those statistics determine in that gate's whitened coordinates, the n-weighted mean of the
/// two lines along the others (em.hpp determined_line). Points along a trajectory through both gates
/// leave directions across it undetermined; there a least squares line takes its slopes from the noise
/// and, a gate width away, predicts 10² times the outputs' spread (docs/reliability.md).
struct MergedFit {
  Gaussian gate;
  Matrix beta;
};

/// `both` is sum(sa, sb).
MergedFit merged_fit(const Expert& a, const Expert& b, const ExpertStatistics& sa, const ExpertStatistics& sb,
                     const ExpertStatistics& both) {
  const double na = sa.weight, nb = sb.weight;
  Gaussian gate = moment_matched(a.gate, na, b.gate, nb);
  const Matrix mean_line = (na * a.beta + nb * b.beta) / (na + nb);
  Matrix beta = determined_line(both, mean_line, gate.cholesky());
  return {std::move(gate), std::move(beta)};
}

/// q − T for a critical value q and the pair's own residuals RSS_a, RSS_b already computed (once per
/// round of merging, not once per pair). RSS(s_a + s_b) is that of the line the merged expert would
/// take, so a pair merges only when the line it would get explains both.
double gain_against(const Expert& a, const Expert& b, const ExpertStatistics& sa, const ExpertStatistics& sb,
                    double residual_a, double residual_b, double pooled_variance, double critical) {
  const ExpertStatistics both = sum(sa, sb);
  const double merged_residual = residual_of(both, merged_fit(a, b, sa, sb, both).beta);
  return critical - (merged_residual - residual_a - residual_b) / pooled_variance;
}

/// q of the test: P(χ²_p > q) = level with p = (D+1)·M, the coefficients the second line adds.
double critical_value(Eigen::Index coefficients, double level) {
  return chi2_quantile(static_cast<double>(coefficients), level);
}

}  // namespace

double merge_gain(const Expert& a, const Expert& b, const ExpertStatistics& sa, const ExpertStatistics& sb,
                  double pooled_variance, double level) {
  return gain_against(a, b, sa, sb, least_squares_residual(sa), least_squares_residual(sb), pooled_variance,
                      critical_value(sa.cross.size(), level));
}

Expert merged_expert(const Expert& a, const Expert& b, const ExpertStatistics& sa, const ExpertStatistics& sb,
                     RlsCentre rls_centre) {
  const double na = sa.weight, nb = sb.weight;
  MergedFit fit = merged_fit(a, b, sa, sb, sum(sa, sb));
  Expert out;
  out.alpha = a.alpha + b.alpha;
  out.gate = std::move(fit.gate);
  out.beta = std::move(fit.beta);
  out.variance = (na * a.variance + nb * b.variance) / (na + nb);
  Matrix pa = a.rls_p, pb = b.rls_p;  // both in the merged gate's coordinates (rls.hpp)
  if (rls_centre == RlsCentre::gate) {
    recentre_rls(pa, out.gate.mean() - a.gate.mean());
    recentre_rls(pb, out.gate.mean() - b.gate.mean());
  }
  const Matrix identity = Matrix::Identity(pa.rows(), pa.cols());
  out.rls_p = solve_spd(solve_spd(pa, identity) + solve_spd(pb, identity), identity);
  out.rls_denominator = a.rls_denominator + b.rls_denominator;
  out.age = std::max(a.age, b.age);
  out.swa = a.swa + b.swa;
  out.evidence = sum(a.evidence, b.evidence);
  return out;
}

int merge_experts(Model& model, Vector& zeta, const std::vector<ExpertStatistics>& stats, double level) {
  const int k = model.size();
  if (k < 2) return 0;
  std::vector<bool> eligible(static_cast<std::size_t>(k));
  std::vector<double> own_residual(static_cast<std::size_t>(k), 0.0);  // RSS_j of each expert's own line
  double total_weight = 0.0, residual = 0.0;                           // for σ̂²
  for (int j = 0; j < k; ++j) {
    const ExpertStatistics& s = stats[static_cast<std::size_t>(j)];
    if (!(s.weight >= kMinWeight)) continue;
    // The Chow test needs each line determined by its own statistics: at least D + 1 effective points.
    eligible[static_cast<std::size_t>(j)] = s.weight >= static_cast<double>(s.gram.rows());
    total_weight += s.weight;
    own_residual[static_cast<std::size_t>(j)] = least_squares_residual(s);
    residual += own_residual[static_cast<std::size_t>(j)];
  }
  const double outputs = static_cast<double>(model.output_dim());
  const double pooled_variance = residual / (outputs * total_weight);
  if (!(pooled_variance > 0.0) || !std::isfinite(pooled_variance)) return 0;

  const double critical = critical_value((model.input_dim() + 1) * model.output_dim(), level);
  struct Candidate {
    int a, b;
    double gain;
  };
  std::vector<Candidate> candidates;
  for (int a = 0; a < k; ++a) {
    if (!eligible[static_cast<std::size_t>(a)]) continue;
    const int b = nearest_neighbour(model, a, eligible);
    if (b < 0) continue;
    const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
    const double gain = gain_against(model.expert(a), model.expert(b), stats[ia], stats[ib], own_residual[ia],
                                     own_residual[ib], pooled_variance, critical);
    if (gain > 0.0) candidates.push_back({a, b, gain});
  }
  // Largest gain first; ties by index, so the order never depends on the sort's implementation.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return x.gain != y.gain ? x.gain > y.gain : (x.a != y.a ? x.a < y.a : x.b < y.b);
  });
  std::vector<bool> used(static_cast<std::size_t>(k), false), remove(static_cast<std::size_t>(k), false);
  for (const Candidate& c : candidates) {
    if (used[static_cast<std::size_t>(c.a)] || used[static_cast<std::size_t>(c.b)]) continue;
    used[static_cast<std::size_t>(c.a)] = used[static_cast<std::size_t>(c.b)] = true;
    const int keep = std::min(c.a, c.b), drop = std::max(c.a, c.b);
    model.expert(keep) = merged_expert(model.expert(keep), model.expert(drop), stats[static_cast<std::size_t>(keep)],
                                       stats[static_cast<std::size_t>(drop)], model.rls_centre());
    zeta(keep) += zeta(drop);
    remove[static_cast<std::size_t>(drop)] = true;
  }
  int removed = 0;
  Vector survivors(k);
  for (int j = 0; j < k; ++j)
    if (!remove[static_cast<std::size_t>(j)]) survivors(j - removed) = zeta(j);
    else ++removed;
  model.remove_experts(remove);
  zeta = survivors.head(k - removed);
  return removed;
}

}  // namespace wsmoe
