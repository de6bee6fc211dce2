#include "core/expert_statistics.hpp"

namespace wsmoe {
namespace {

/// [[I, from − to], [0, 1]]: maps z = [x − from; 1] to z' = [x − to; 1].
Matrix shift_matrix(const Vector& from, const Vector& to) {
  const auto d = from.size();
  Matrix t = Matrix::Identity(d + 1, d + 1);
  t.topRightCorner(d, 1) = from - to;
  return t;
}

}  // namespace

Matrix recentre_gram(const Matrix& gram, const Vector& from, const Vector& to) {
  const Matrix t = shift_matrix(from, to);
  return t * gram * t.transpose();
}

ExpertStatistics recentred(const ExpertStatistics& stats, const Vector& to) {
  if (stats.empty()) return stats;
  const Matrix t = shift_matrix(stats.centre, to);
  return {to, stats.weight, t * stats.gram * t.transpose(), t * stats.cross, stats.target_energy};
}

ExpertStatistics scaled(const ExpertStatistics& stats, double factor) {
  if (stats.empty()) return stats;
  return {stats.centre, factor * stats.weight, factor * stats.gram, factor * stats.cross,
          factor * stats.target_energy};
}

ExpertStatistics sum(const ExpertStatistics& a, const ExpertStatistics& b) {
  if (b.empty()) return a;
  if (a.empty()) return b;
  const ExpertStatistics moved = recentred(b, a.centre);
  return {a.centre, a.weight + moved.weight, a.gram + moved.gram, a.cross + moved.cross,
          a.target_energy + moved.target_energy};
}

}  // namespace wsmoe
