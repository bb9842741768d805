#include "softbench/tracking/correspondences.h"

#include <cmath>

#include "softbench/common/check.h"

namespace sb::tracking {

void CorrespondenceOptions::Validate(const std::string& prefix) const {
  if (!(max_distance > 0) || !std::isfinite(max_distance))
    InvalidArgument(prefix + ".max_distance", max_distance, "must be finite and > 0 [m]");
}

int FindCorrespondences(const Points& p, const std::vector<int>& visible, const Points& d, int d_count,
                        const NeighbourIndex& d_tree, const CorrespondenceOptions& o, std::vector<int>* matched,
                        Points* targets, CorrespondenceScratch* sc) {
  SB_CHECK(matched && targets && sc);
  SB_CHECK(d_tree.Size() == d_count);
  matched->clear();
  const int nv = static_cast<int>(visible.size());
  if (nv == 0 || d_count == 0) return 0;
  if (sc->pv.cols() < nv) {
    sc->pv.resize(3, nv);
    sc->sum.resize(3, nv);
    sc->cnt.resize(nv);
  }
  for (int a = 0; a < nv; ++a) sc->pv.col(a) = p.col(visible[a]);
  sc->sum.leftCols(nv).setZero();
  std::fill(sc->cnt.begin(), sc->cnt.begin() + nv, 0);
  // Both directions in one pass over the cloud grid (the same answers as a grid over pv
  // queried by every cloud point, and the cloud grid queried by every visible point).
  if (static_cast<int>(sc->nn_d.size()) < d_count) sc->nn_d.resize(d_count);
  if (static_cast<int>(sc->nn_v.size()) < nv) sc->nn_v.resize(nv);
  sc->fallback = d_tree.NearestMutual(sc->pv, nv, sc->nn_v.data(), sc->nn_d.data(), &sc->mutual);
  for (int k = 0; k < d_count; ++k) {
    const int a = sc->nn_d[k];
    sc->sum.col(a) += d.col(k);
    ++sc->cnt[a];
  }
  if (targets->cols() < nv) targets->resize(3, nv);
  const double maxd2 = o.max_distance * o.max_distance;
  int na = 0;
  for (int a = 0; a < nv; ++a) {
    const Vec3 pa = sc->pv.col(a);
    const int q = sc->nn_v[a];
    Vec3 target = d.col(q);
    if (o.two_way && sc->cnt[a] > 0) target = 0.5 * (target + sc->sum.col(a) / sc->cnt[a]);
    if ((target - pa).squaredNorm() > maxd2) continue;
    matched->push_back(visible[a]);
    targets->col(na++) = target;
  }
  return na;
}

}  // namespace sb::tracking
