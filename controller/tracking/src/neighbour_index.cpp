#include "softbench/tracking/neighbour_index.h"

#include <nanoflann.hpp>

#include <string>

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

struct NeighbourIndex::Impl {
  ColumnsAdaptor data;
  std::unique_ptr<Tree> tree;
};

NeighbourIndex::NeighbourIndex() : impl_(std::make_unique<Impl>()) {}
NeighbourIndex::~NeighbourIndex() = default;
NeighbourIndex::NeighbourIndex(NeighbourIndex&&) noexcept = default;
NeighbourIndex& NeighbourIndex::operator=(NeighbourIndex&&) noexcept = default;

void NeighbourIndex::Build(const Points& P, int count, unsigned queries) {
  const int n = count < 0 ? static_cast<int>(P.cols()) : count;
  SB_CHECK(n <= P.cols());
  impl_->data.P = &P;
  impl_->data.n = n;
  size_ = n;
  built_ = 0;
  for (int j = 0; j < n; ++j)
    if (!P.col(j).allFinite()) InvalidArgument("point_grid.points[" + std::to_string(j) + "]", "non-finite", "must be finite");
  Prepare(queries);
}

void NeighbourIndex::Prepare(unsigned queries) {
  SB_CHECK(impl_->data.P != nullptr || queries == 0);
  const unsigned todo = queries & ~built_;
  if (todo & kNearest) grid_.Build(*impl_->data.P, size_, 0.0, PointGrid::kCellsPerPoint);
  if (todo & kMutual) mutual_.Build(*impl_->data.P, size_, 0.0, kMutualCellsPerPoint);
  if ((todo & kKNearest) && size_ > 0) {
    if (!impl_->tree)
      impl_->tree = std::make_unique<Tree>(3, impl_->data,
                                           nanoflann::KDTreeSingleIndexAdaptorParams(
                                               kLeafSize, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex));
    impl_->tree->buildIndex();
  }
  built_ |= queries;
}

int NeighbourIndex::KNearest(const Vec3& q, int k, int* idx, double* dist2) const {
  SB_CHECK(built_ & kKNearest);
  if (size_ == 0 || k <= 0) return 0;
  static_assert(sizeof(int) == sizeof(uint32_t));
  nanoflann::KNNResultSet<double, uint32_t> rs(static_cast<uint32_t>(k));
  rs.init(reinterpret_cast<uint32_t*>(idx), dist2);
  impl_->tree->findNeighbors(rs, q.data(), nanoflann::SearchParams());
  return static_cast<int>(rs.size());
}

}  // namespace sb::tracking
