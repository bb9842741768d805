// Sag under gravity vs stiffness, at default settings, for every object type.
#include <catch2/catch.hpp>

#include "softbench/sim/sag_study.h"

using namespace sb;
using namespace sb::sim;

namespace {

// Three values over two decades; sag must fall strictly with stiffness, every run must
// settle (never diverge) and the object must actually sag.
void CheckMonotone(ObjectKind kind, SagFixture fixture, double k_mid) {
  const ObjectSpec spec = DefaultSpec(kind);
  SagStudyOptions o;
  o.fixture = fixture;
  const auto rows = RunSagStudy(spec, {0.1 * k_mid, k_mid, 10 * k_mid}, o);
  INFO(FormatSagTable(spec, rows));
  REQUIRE(rows.size() == 3);
  for (const auto& r : rows) CHECK(r.status == SimStatus::kOk);
  CHECK(rows[0].sag > rows[1].sag);
  CHECK(rows[1].sag > rows[2].sag);
  CHECK(rows[2].sag > 0.0);
  // a real decrease, not rounding noise
  CHECK(rows[0].sag > 1.5 * rows[2].sag);
}

}  // namespace

TEST_CASE("foam cantilever sag is monotone and proportional to 1/E", "[sim][sag][slow]") {
  const ObjectSpec foam = FoamBlockSpec();
  const auto rows = RunSagStudy(foam, {1e4, 1e5, 1e6});
  INFO(FormatSagTable(foam, rows));
  for (const auto& r : rows) REQUIRE(r.status == SimStatus::kOk);
  // sag·E constant within ±15 % over two decades (linear regime; 1e4 is ~20 % strain at the root)
  const double c_ref = rows[2].sag * rows[2].stiffness;
  for (const auto& r : rows) CHECK(r.sag * r.stiffness == Approx(c_ref).epsilon(0.15));
  // and within the linear-tet locking band of Timoshenko beam theory: for 0.2×0.05×0.05,
  // ρ = 50, ν = 0.3: wL⁴/8EI + wL²/2κGA = (470.8 + 30.6)/E = 501.4/E [m]; 16×5×5 linear
  // tets are stiffer (locking), the notes measured 0.83 of it at this resolution
  CHECK(c_ref / 501.4 == Approx(0.83).epsilon(0.1));
}

TEST_CASE("rope sag between two grippers is monotone in E", "[sim][sag][slow]") {
  CheckMonotone(ObjectKind::kRope, SagFixture::kTwoEnds, 1e7);
}
TEST_CASE("string sag between two grippers is monotone in ks", "[sim][sag][slow]") {
  CheckMonotone(ObjectKind::kString, SagFixture::kTwoEnds, 1e4);
}
TEST_CASE("cloth sag between two grippers is monotone in ks", "[sim][sag][slow]") {
  CheckMonotone(ObjectKind::kCloth, SagFixture::kTwoEnds, 1e3);
}
TEST_CASE("paper cantilever sag is monotone in E", "[sim][sag][slow]") {
  CheckMonotone(ObjectKind::kPaper, SagFixture::kCantilever, 1e6);
}
TEST_CASE("shoe sole cantilever sag is monotone in E", "[sim][sag][slow]") {
  CheckMonotone(ObjectKind::kShoeSole, SagFixture::kCantilever, 3e5);
}
TEST_CASE("foam cylinder cantilever sag is monotone in E", "[sim][sag][slow]") {
  CheckMonotone(ObjectKind::kFoamCylinder, SagFixture::kCantilever, 5e4);
}
TEST_CASE("convoluted foam cantilever sag is monotone in E", "[sim][sag][slow]") {
  CheckMonotone(ObjectKind::kConvolutedFoam, SagFixture::kCantilever, 3e4);
}

TEST_CASE("a two-decade stiffness sweep never diverges under a gripper command", "[sim][stability][slow]") {
  for (ObjectKind kind : {ObjectKind::kRope, ObjectKind::kString, ObjectKind::kCloth, ObjectKind::kPaper,
                          ObjectKind::kFoamBlock, ObjectKind::kShoeSole, ObjectKind::kFoamCylinder,
                          ObjectKind::kConvolutedFoam}) {
    for (double factor : {0.1, 10.0}) {
      ObjectSpec spec = DefaultSpec(kind);
      SetStiffness(&spec, factor * Stiffness(spec));
      INFO(ToString(kind) << " " << StiffnessName(kind) << " = " << Stiffness(spec));
      SimWorld w(spec);
      for (int end = 0; end < 2; ++end) {
        const auto nodes = SagGripNodes(spec, w.mesh(), end, 0.0);
        Isometry3 X = Isometry3::Identity();
        Vec3 c = Vec3::Zero();
        for (int i : nodes) c += w.mesh().rest_nodes_W.col(i);
        X.translation() = c / nodes.size();
        w.AddGripper({"end" + std::to_string(end), X, GraspSelector{nodes, 0, 0.0}});
      }
      // the notes' command: 5 cm/s + 0.3 rad/s at one end, mirrored at the other, 0.3 s
      w.SetAllGripperTwists({Twist{Vec3(0, 0, 0.05), Vec3(0, 0.3, 0)}, Twist{Vec3(-0.05, 0, 0.05), Vec3(0, -0.3, 0)}});
      const StepResult r = w.Advance(0.3);
      INFO(r.BriefReport());
      CHECK(r.status == SimStatus::kOk);
      CHECK(w.NodePositions().allFinite());
    }
  }
}
