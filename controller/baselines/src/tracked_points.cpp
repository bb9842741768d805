#include "softbench/baselines/tracked_points.h"

#include <Eigen/Eigenvalues>
#include <optional>
#include <stdexcept>

#include "softbench/common/object_kinds.h"
#include "softbench/servo/partition.h"
#include "softbench/tracking/tracker.h"

namespace sb::ctrl {

namespace {

bool IsLinearKind(const std::string& kind) { return IsLinearObjectKind(kind); }  // softbench/common/object_kinds.h

class ArapPointTracker final : public PointTracker {
 public:
  void Begin(const EpisodeInfo& info) override {
    info_ = info;
    lattice::LatticeOptions lo;
    lo.nodes = LatticeNodesFor(info.object_kind, info.rest_cloud);
    model_.emplace(lattice::LatticeModel::Build(info.rest_cloud, lo));
    // The arap controller's tracker settings for this kind of object (rope policy included).
    tracker_.emplace(*model_, tracking::TrackerOptionsFor(info.object_kind), Isometry3::Identity());
    view_.K = info.camera.K;
    view_.X_WC = info.camera.X_WC;
  }

  void OnGrasp(const Grasp& grasp) override {
    if (!tracker_) throw std::logic_error("point tracker: OnGrasp before Begin");
    tracker_->Reset(model_->RestNodes());
    std::vector<Vec3> origins;
    for (const auto& X : grasp.X_WG) origins.push_back(X.translation());
    const auto gripped = servo::NearestNodes(model_->RestNodes(), origins, 8);
    for (size_t g = 0; g < gripped.size(); ++g) tracker_->SetKnownNodes(static_cast<int>(g), gripped[g], grasp.X_WG[g]);
  }

  bool Update(const Observation& frame, std::string* reason) override {
    if (!frame.cloud || frame.cloud->Size() == 0) {
      *reason = "the camera saw no object pixel";
      return false;
    }
    std::vector<tracking::GripperPose> gp;
    for (size_t g = 0; g < frame.X_WG.size(); ++g) gp.push_back({static_cast<int>(g), frame.X_WG[g]});
    const tracking::TrackResult r = tracker_->Track(*frame.cloud, view_.X_WC.translation(), gp, &view_);
    if (r.status == tracking::TrackStatus::kTrackingLost || r.status == tracking::TrackStatus::kSolveFailed) {
      *reason = r.reason;
      return false;
    }
    return true;
  }

  const Points& Estimate() const override { return tracker_ ? tracker_->ObjectShape() : info_.rest_cloud; }

  Drawing Draw() const override {
    Drawing d;
    if (!tracker_) return d;
    d.nodes = tracker_->LatticeShape();
    const auto& off = model_->NeighbourOffsets();
    const auto& idx = model_->NeighbourIndices();
    std::vector<std::pair<int, int>> e;
    for (int i = 0; i < model_->NumNodes(); ++i)
      for (int k = off[i]; k < off[i + 1]; ++k)
        if (i < idx[k]) e.emplace_back(i, idx[k]);
    d.edges.resize(2, static_cast<Eigen::Index>(e.size()));
    for (size_t k = 0; k < e.size(); ++k) d.edges.col(static_cast<Eigen::Index>(k)) << e[k].first, e[k].second;
    return d;
  }

 private:
  EpisodeInfo info_;
  std::optional<lattice::LatticeModel> model_;
  std::optional<tracking::Tracker> tracker_;
  tracking::CameraView view_;
};

}  // namespace

std::array<int, 3> LatticeNodesFor(const std::string& object_kind, const Points& rest_cloud) {
  if (IsLinearKind(object_kind)) return {15, 3, 3};
  if (object_kind == "paper" || object_kind == "cloth") return {8, 8, 3};
  if (rest_cloud.cols() < 4) throw std::invalid_argument("rest_cloud: fewer than 4 points");
  const Vec3 mean = rest_cloud.rowwise().mean();
  const Points c = rest_cloud.colwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Mat3> es(c * c.transpose());
  // Extents along the principal axes, largest first (eigenvalues come ascending).
  Vec3 ext;
  for (int a = 0; a < 3; ++a) {
    const Eigen::RowVectorXd t = es.eigenvectors().col(2 - a).transpose() * c;
    ext(a) = t.maxCoeff() - t.minCoeff();
  }
  if (ext(1) < 0.2 * ext(0)) return {15, 3, 3};
  if (ext(2) < 0.2 * ext(1)) return {8, 8, 3};
  return {8, 4, 4};
}

std::unique_ptr<PointTracker> MakeArapPointTracker() { return std::make_unique<ArapPointTracker>(); }

}  // namespace sb::ctrl
