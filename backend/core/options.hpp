#pragma once
/// Options of every phase, with the defaults of docs/config.md (the thesis'
/// sine set-up). The experiment layer maps the JSON config keys of the same
/// names onto these structs; the core never sees JSON.
#include <span>
#include <variant>

#include "core/named_enum.hpp"

namespace wsmoe {

/// How the day's split test decides that no gate covers x (§3 step 1).
enum class SplitTest {
  density,      ///< the thesis: no gate has p_j(x) ≥ splitting_threshold
  mahalanobis,  ///< scale-free: for every gate P(χ²_D > d_j²(x)) < splitting_threshold ∈ (0, 1)
};
inline constexpr EnumName<SplitTest> kSplitTestNames[] = {
    {SplitTest::density, "density"}, {SplitTest::mahalanobis, "mahalanobis"}};
constexpr std::span<const EnumName<SplitTest>> enum_names(SplitTest) { return kSplitTestNames; }

/// Which covariance the split test measures a gate's coverage with.
enum class SplitCovariance {
  initial,  ///< default: gate_variance·I around μ_j, the width every expert starts with
  gate,     ///< literal: the gate's current Σ_j, which the night's EM may have widened
};
inline constexpr EnumName<SplitCovariance> kSplitCovarianceNames[] = {
    {SplitCovariance::initial, "initial"}, {SplitCovariance::gate, "gate"}};
constexpr std::span<const EnumName<SplitCovariance>> enum_names(SplitCovariance) { return kSplitCovarianceNames; }

/// Whether the gates' means and covariances follow (4.2)–(4.3) by day (pitfall "gate widening").
enum class GateAdaptation {
  fixed,  ///< default: μ_j and Σ_j stay where the expert was created (α_j and D_j still update)
  mean,   ///< μ_j follows (4.2); Σ_j stays at its initial width
  full,   ///< literal (4.2)–(4.3)
};
inline constexpr EnumName<GateAdaptation> kGateAdaptationNames[] = {
    {GateAdaptation::fixed, "fixed"}, {GateAdaptation::mean, "mean"}, {GateAdaptation::full, "full"}};
constexpr std::span<const EnumName<GateAdaptation>> enum_names(GateAdaptation) { return kGateAdaptationNames; }

/// How a new expert's β starts (pitfall "dead experts").
enum class NewExpert {
  own_point,  ///< default: β = [0; y], predicting the point that created it
  nearest,    ///< copy β of the gate nearest to x (own_point when the model is empty)
  random,     ///< literal: every entry uniform in [−expert_init_range, expert_init_range]
};
inline constexpr EnumName<NewExpert> kNewExpertNames[] = {
    {NewExpert::own_point, "own_point"}, {NewExpert::nearest, "nearest"}, {NewExpert::random, "random"}};
constexpr std::span<const EnumName<NewExpert>> enum_names(NewExpert) { return kNewExpertNames; }

/// The RLS forgetting (pitfall "RLS windup").
enum class Forgetting {
  weighted,  ///< default: λ_eff = 1 − (1 − λ) w, so an expert that is barely active barely forgets
  literal,   ///< (3.8) with a constant λ
};
inline constexpr EnumName<Forgetting> kForgettingNames[] = {
    {Forgetting::weighted, "weighted"}, {Forgetting::literal, "literal"}};
constexpr std::span<const EnumName<Forgetting>> enum_names(Forgetting) { return kForgettingNames; }

/// The coordinates an expert's RLS regresses on (rls.hpp). β is stored in x̃ = [x; 1] coordinates either way.
enum class RlsCentre {
  origin,  ///< the thesis: x̃ = [x; 1], so P = p_init·I is a prior on the intercept at x = 0
  gate,    ///< z = [x − μ_j; 1] (RFWR's centring), so P = p_init·I is a prior on the intercept at the gate
};
inline constexpr EnumName<RlsCentre> kRlsCentreNames[] = {{RlsCentre::origin, "origin"}, {RlsCentre::gate, "gate"}};
constexpr std::span<const EnumName<RlsCentre>> enum_names(RlsCentre) { return kRlsCentreNames; }

struct OnlineOptions {
  double splitting_threshold = 1e-60;
  SplitTest split_test = SplitTest::density;
  /// With `gate`, gates that EM widened at night cover far beyond their data under a low density
  /// threshold, so later days create few experts and retrain old ones on new regions (gate widening
  /// across days); `initial` keeps the split test at the width the threshold was chosen for.
  SplitCovariance split_covariance = SplitCovariance::initial;
  double forgetting_factor = 0.95;  ///< λ of (3.8)
  double window = 25.0;             ///< L of (4.1), (4.4)
  double p_init = 200.0;            ///< P = p_init·I for a new expert
  double gate_variance = 0.001;     ///< Σ = gate_variance·I for a new expert
  double expert_variance = 0.1;     ///< σ² of every expert
  int init_experts = 1;             ///< the first n samples of the first day each create an expert
  GateAdaptation gate_adaptation = GateAdaptation::fixed;
  NewExpert new_expert = NewExpert::own_point;
  Forgetting forgetting = Forgetting::weighted;
  /// With `origin` on raw inputs far from 0, p_init·I leaves a slope along a direction the expert's data
  /// do not vary in free to absorb intercept corrections of size |x|; `gate` keeps it at its prior.
  RlsCentre rls_centre = RlsCentre::origin;
  double expert_init_range = 1.0;   ///< for new_expert = random
  /// Experts with h_j below this skip the μ, Σ and RLS updates (α_j and D_j decay for all),
  /// which makes a step cost O(active experts) after the O(K) split test and normalisation.
  double active_threshold = 1e-10;
};

enum class PruneRule {
  protected_,  ///< default "protected": prune k if Σ_n g_k(x_n) ≥ 1 on today's data and ζ_k < threshold
  swa,         ///< the thesis' §6.1.3: prune k if ζ_k / t_k² < threshold
  merge,       ///< merge neighbouring experts when one explains their points almost as well (merging.hpp)
};
inline constexpr EnumName<PruneRule> kPruneRuleNames[] = {
    {PruneRule::protected_, "protected"}, {PruneRule::swa, "swa"}, {PruneRule::merge, "merge"}};
constexpr std::span<const EnumName<PruneRule>> enum_names(PruneRule) { return kPruneRuleNames; }

struct PruningOptions {
  bool enabled = true;
  double threshold = 1e-6;  ///< protected and swa; merge has no threshold
  PruneRule rule = PruneRule::protected_;
  /// merge: the level of the likelihood-ratio test (merging.hpp); higher merges less. 0.2 rather than
  /// the customary 0.05: a wrong merge loses what an expert knew, a missed one costs only its parameters
  /// (the suite: docs/continual.md).
  double merge_level = 0.2;
};

/// The inputs an expert's KL bound (4.31) averages its predictive change over.
enum class ExpertKl {
  data,  ///< today's data, ‖X̃(β − β_ref)‖²/(2σ²N) (the thesis)
  gate,  ///< inputs drawn from the expert's reference gate, E_{x∼N(μ_ref, Σ_ref)} ‖(β − β_ref)ᵀx̃‖²/(2σ²)
};
inline constexpr EnumName<ExpertKl> kExpertKlNames[] = {{ExpertKl::data, "data"}, {ExpertKl::gate, "gate"}};
constexpr std::span<const EnumName<ExpertKl>> enum_names(ExpertKl) { return kExpertKlNames; }

/// What the night's M-step fits each expert to (evidence.hpp).
enum class Evidence {
  today,       ///< today's points only (the thesis)
  remembered,  ///< today's points and the statistics the expert kept from earlier nights (incremental EM)
};
inline constexpr EnumName<Evidence> kEvidenceNames[] = {{Evidence::today, "today"}, {Evidence::remembered, "remembered"}};
constexpr std::span<const EnumName<Evidence>> enum_names(Evidence) { return kEvidenceNames; }

/// What ζ_k of the bound ε_k = max_bound·ζ_k (4.29) is.
enum class BoundShare {
  activity,  ///< the thesis: the expert's share of the day's activity, normalised over the experts
  evidence,  ///< today's share of the expert's own evidence, n_k / (n_k + W_k) (trust_region.hpp)
};
inline constexpr EnumName<BoundShare> kBoundShareNames[] = {{BoundShare::activity, "activity"},
                                                            {BoundShare::evidence, "evidence"}};
constexpr std::span<const EnumName<BoundShare>> enum_names(BoundShare) { return kBoundShareNames; }

struct OptimizationOptions {
  bool enabled = true;
  bool bounds = true;              ///< KL trust regions (§4 step 2); off = plain EM
  double max_bound = 1.0;          ///< ε_k = max_bound · ζ_k
  BoundShare bound_share = BoundShare::activity;  ///< what ζ_k is
  int iterations = 40;
  bool time_consolidation = true;  ///< ε_k ← ε_k / t_k²
  /// Bounded EM: the priors α move too only as far as KL(α_ref ‖ α) ≤ Σ_k ε_k (trust_region.hpp
  /// bounded_prior_step); false (the thesis) sets them by (2.14) however small the bounds.
  bool bound_priors = false;
  /// With `data`, an expert whose gate lies away from today's points may turn its line freely outside
  /// them (the bound only sees today's inputs), which ruins its own region; `gate` bounds the change
  /// where the expert is responsible.
  ExpertKl expert_kl = ExpertKl::data;
  /// Unbounded EM: an expert with fewer effective points than D + 1 keeps its line (em.hpp).
  bool keep_underdetermined = false;
  /// Unbounded EM: a line moves only along the directions its points determine (em.hpp determined_line).
  bool keep_undetermined_directions = false;
  /// Unbounded EM: no eigenvalue of a gate's Σ below covariance_floor × online.gate_variance (em.hpp).
  double covariance_floor = 0.0;
  bool learn_expert_variance = false;  ///< unbounded EM only
  Evidence evidence = Evidence::today;
  /// With remembered evidence: the factor a night's statistics are multiplied by at each later night.
  double evidence_decay = 1.0;
};

struct SleepOptions {
  int max_cycles = 3;
};

enum class ValidationRule {
  relative,        ///< reject when LL_after < LL_before − tolerance·|LL_before|
  per_point,       ///< reject when the mean LL per point fell by more than tolerance
  per_point_rmse,  ///< per_point, or reject when the mean prediction's RMSE rose by more than rmse_tolerance (relative)
};
inline constexpr EnumName<ValidationRule> kValidationRuleNames[] = {{ValidationRule::relative, "relative"},
                                                                    {ValidationRule::per_point, "per_point"},
                                                                    {ValidationRule::per_point_rmse, "per_point_rmse"}};
constexpr std::span<const EnumName<ValidationRule>> enum_names(ValidationRule) { return kValidationRuleNames; }
enum class ValidationData {
  test,     ///< the test set, as the thesis did
  day,      ///< today's data only
  holdout,  ///< a fraction of today's points, withheld from the day's learning and the night's EM
};
inline constexpr EnumName<ValidationData> kValidationDataNames[] = {
    {ValidationData::test, "test"}, {ValidationData::day, "day"}, {ValidationData::holdout, "holdout"}};
constexpr std::span<const EnumName<ValidationData>> enum_names(ValidationData) { return kValidationDataNames; }

struct ValidationOptions {
  bool enabled = true;
  double tolerance = 0.05;
  ValidationRule rule = ValidationRule::relative;
  ValidationData data = ValidationData::test;
  double rmse_tolerance = 0.05;    ///< per_point_rmse: the RMSE may rise by this fraction of its value before
  double holdout_fraction = 0.1;   ///< holdout: the fraction of each day's points withheld (validation.hpp)
  double replay = 0.0;             ///< pseudo-points of the regions today does not reach (replay.hpp); 0: none
};

enum class EmInit {
  even,      ///< gate means evenly spaced over the range for D = 1, k-means++ for D > 1
  kmeanspp,  ///< "kmeans++": k-means++ seeding on the inputs
  random,    ///< K distinct training inputs drawn at random
};
inline constexpr EnumName<EmInit> kEmInitNames[] = {
    {EmInit::even, "even"}, {EmInit::kmeanspp, "kmeans++"}, {EmInit::random, "random"}};
constexpr std::span<const EnumName<EmInit>> enum_names(EmInit) { return kEmInitNames; }

/// em.gate_variance: "auto" (each input's variance / K), "per_input" (each input's variance / D), or a number.
enum class GateVarianceRule { auto_, per_input };
inline constexpr EnumName<GateVarianceRule> kGateVarianceRuleNames[] = {
    {GateVarianceRule::auto_, "auto"}, {GateVarianceRule::per_input, "per_input"}};
constexpr std::span<const EnumName<GateVarianceRule>> enum_names(GateVarianceRule) { return kGateVarianceRuleNames; }
using GateVarianceSetting = std::variant<GateVarianceRule, double>;

/// The responsibilities of method em's first E-step.
enum class EmFirstStep {
  gating,  ///< default: h_nk = g_k(x_n) (2.6), so the random experts are first fitted to their gates' regions
  joint,   ///< literal (2.12) from the random experts: an expert that predicts its region badly never recovers
};
inline constexpr EnumName<EmFirstStep> kEmFirstStepNames[] = {
    {EmFirstStep::gating, "gating"}, {EmFirstStep::joint, "joint"}};
constexpr std::span<const EnumName<EmFirstStep>> enum_names(EmFirstStep) { return kEmFirstStepNames; }

struct EmOptions {
  int experts = 20;
  int iterations = 40;
  EmInit init = EmInit::even;
  GateVarianceSetting gate_variance = GateVarianceRule::auto_;
  double expert_init_range = 1.0;
  EmFirstStep first_step = EmFirstStep::gating;
  double expert_variance = 0.1;  ///< σ² at the start (online.expert_variance in the config)
  bool learn_expert_variance = false;
};

/// How samples are presented by day (§3).
enum class Order {
  shuffled,  ///< a new random order every epoch, from the trial's seed
  sorted,    ///< sorted along the split column
};
inline constexpr EnumName<Order> kOrderNames[] = {{Order::shuffled, "shuffled"}, {Order::sorted, "sorted"}};
constexpr std::span<const EnumName<Order>> enum_names(Order) { return kOrderNames; }

}  // namespace wsmoe
