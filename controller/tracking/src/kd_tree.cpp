#include "softbench/tracking/kd_tree.h"

#include <nanoflann.hpp>

#include <string>

#include "softbench/common/check.h"

namespace sb::tracking {
namespace {

// nanoflann dataset adaptor over the first `n` columns of a 3×N matrix.
struct ColumnsAdaptor {
  const Points* P = nullptr;
  int n = 0;
  size_t kdtree_get_point_count() const { return static_cast<size_t>(n); }
  double kdtree_get_pt(size_t i, size_t d) const { return (*P)(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(i)); }
  template <class Bbox>
  bool kdtree_get_bbox(Bbox&) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, ColumnsAdaptor>, ColumnsAdaptor, 3, uint32_t>;

// Leaf size 10–20 was the measured optimum.
constexpr int kLeafSize = 12;

}  // namespace

struct PointKdTree::Impl {
  ColumnsAdaptor data;
  std::unique_ptr<Tree> tree;
  bool built = false;  // the k-d tree matches `data` (KNearest builds it on demand)
};

PointKdTree::PointKdTree() : impl_(std::make_unique<Impl>()) {}
PointKdTree::~PointKdTree() = default;
PointKdTree::PointKdTree(PointKdTree&&) noexcept = default;
PointKdTree& PointKdTree::operator=(PointKdTree&&) noexcept = default;

void PointKdTree::Build(const Points& P, int count) {
  const int n = count < 0 ? static_cast<int>(P.cols()) : count;
  SB_CHECK(n <= P.cols());
  impl_->data.P = &P;
  impl_->data.n = n;
  impl_->built = false;
  size_ = n;
  for (int j = 0; j < n; ++j)
    if (!P.col(j).allFinite()) InvalidArgument("point_grid.points[" + std::to_string(j) + "]", "non-finite", "must be finite");
  grid_built_ = mutual_built_ = false;
}

void PointKdTree::BuildGrid(PointGrid* g, double cells_per_point) const {
  g->Build(*impl_->data.P, size_, 0.0, cells_per_point);
}

int PointKdTree::KNearest(const Vec3& q, int k, int* idx, double* dist2) const {
  if (size_ == 0 || k <= 0) return 0;
  if (!impl_->built) {
    if (!impl_->tree)
      impl_->tree = std::make_unique<Tree>(3, impl_->data,
                                           nanoflann::KDTreeSingleIndexAdaptorParams(
                                               kLeafSize, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex));
    impl_->tree->buildIndex();
    impl_->built = true;
  }
  static_assert(sizeof(int) == sizeof(uint32_t));
  nanoflann::KNNResultSet<double, uint32_t> rs(static_cast<uint32_t>(k));
  rs.init(reinterpret_cast<uint32_t*>(idx), dist2);
  impl_->tree->findNeighbors(rs, q.data(), nanoflann::SearchParams());
  return static_cast<int>(rs.size());
}

}  // namespace sb::tracking
