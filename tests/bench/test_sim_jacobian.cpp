// The bench's "sim" Jacobian (bench/src/sim_jacobian.h): consistency with a real, longer
// command on the world, stiffness scale acting on the clone only, statuses.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "sim_jacobian.h"
#include "softbench/bench/jacobians.h"
#include "softbench/sim/sag_study.h"

using namespace sb;
using namespace sb::bench;

namespace {

// A template, not `const Points&`: a MatrixXd J_sp converted to a 3xN Points compared only
// its first 3N entries (and trips Eigen's size assertion in the asan build).
template <class M>
bool BitIdentical(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

// A coarse paper cantilever held at its x-min edge by one gripper, settled: soft enough that
// its response depends on E (the sag is E-dependent), small enough for a quick test.
struct Cantilever {
  std::unique_ptr<sim::SimWorld> world;
  std::vector<sim::SurfaceSample> samples;
  Points p_u;
  std::optional<lattice::LatticeModel> model;
  std::vector<int> servoed;

  explicit Cantilever(double E = 2e5) {
    sim::ObjectSpec spec = sim::DefaultSpec(sim::ObjectKind::kPaper);
    spec.nodes = Eigen::Vector3i(7, 5, 2);
    spec.material.youngs_modulus = E;
    sim::WorldOptions wo;
    wo.dt = 1.0 / 60;
    world = std::make_unique<sim::SimWorld>(spec, wo);
    const auto nodes = sim::SagGripNodes(world->spec(), world->mesh(), 0, 0.0);
    Isometry3 X = Isometry3::Identity();
    Vec3 c = Vec3::Zero();
    for (int i : nodes) c += world->mesh().rest_nodes_W.col(i);
    X.translation() = c / nodes.size();
    world->AddGripper({"g", X, sim::GraspSelector{nodes, 0, 0.0}});
    sim::SurfaceSampleOptions so;
    so.count = 200;
    samples = world->SampleRestSurface(so);
    p_u = world->Evaluate(samples);
    lattice::LatticeOptions lo;
    lo.nodes = {5, 4, 2};
    model.emplace(lattice::LatticeModel::Build(p_u, lo));
    // Servo the far half of the lattice (away from the gripper).
    const Points& s0 = model->RestNodes();
    for (int i = 0; i < model->NumNodes(); ++i)
      if (s0(0, i) > s0.row(0).mean()) servoed.push_back(i);
    REQUIRE(world->Settle().ok());
  }
};

}  // namespace

TEST_CASE("sim Jacobian translation columns match a longer real command on the world", "[bench][sim_jacobian]") {
  Cantilever c;
  SimJacobian sj(*c.model, c.servoed, c.samples, c.p_u, {});
  const servo::JacobianResult J = sj.Compute(*c.world);
  REQUIRE(J.status == servo::JacobianStatus::kOk);
  REQUIRE(J.J_sp.rows() == 3 * static_cast<int>(c.servoed.size()));
  REQUIRE(J.J_sp.cols() == 6);
  REQUIRE(J.J_sp.allFinite());

  // The real thing: a 1 cm command (5× the Jacobian's step) on a clone, one-sided.
  const NodeFit fit(*c.model, c.p_u, SimJacobianOptions{}.regularisation);
  const Points n0 = fit.Nodes(c.world->Evaluate(c.samples));
  const double d = 0.01;
  for (int axis : {0, 2}) {
    auto w = c.world->Clone();
    Twist tw;
    tw.v[axis] = d / 0.5;
    REQUIRE(w->Command({tw}, 0.5).ok());
    const Points n1 = fit.Nodes(w->Evaluate(c.samples));
    Eigen::VectorXd fd(J.J_sp.rows());
    for (size_t a = 0; a < c.servoed.size(); ++a) fd.segment<3>(3 * a) = (n1.col(c.servoed[a]) - n0.col(c.servoed[a])) / d;
    const double err = (J.J_sp.col(axis) - fd).norm() / fd.norm();
    INFO("axis " << axis << ": relative difference " << err);
    CHECK(err < 0.1);
    // Negative control: the other translation column does not match this motion.
    const int other = axis == 0 ? 2 : 0;
    CHECK((J.J_sp.col(other) - fd).norm() / fd.norm() > 0.5);
  }
}

TEST_CASE("sim stiffness scale changes the clone only", "[bench][sim_jacobian]") {
  Cantilever c(5e4);  // soft: a sag of several cm, so its 1/E dependence shows
  const Points x0 = c.world->NodePositions();
  const double t0 = c.world->time();
  SimJacobianOptions o1, o10;
  o10.stiffness_scale = 10.0;
  SimJacobian s1(*c.model, c.servoed, c.samples, c.p_u, o1), s1b(*c.model, c.servoed, c.samples, c.p_u, o1),
      s10(*c.model, c.servoed, c.samples, c.p_u, o10);
  const auto J1 = s1.Compute(*c.world);
  const auto J10 = s10.Compute(*c.world);
  const auto J1b = s1b.Compute(*c.world);
  // ground truth untouched: same state, same clock, same material
  CHECK(BitIdentical(c.world->NodePositions(), x0));
  CHECK(c.world->time() == t0);
  CHECK(c.world->spec().material.youngs_modulus == 5e4);
  REQUIRE(J1.status == servo::JacobianStatus::kOk);
  REQUIRE(J10.status != servo::JacobianStatus::kNonFinite);
  // deterministic: the same scale gives the same matrix ...
  CHECK(BitIdentical(J1.J_sp, J1b.J_sp));
  // ... and a 10× stiffer model a measurably different one. Why only the rotation columns:
  // with displacement-driven grippers the translation columns are a rigid motion of the
  // cantilever whatever E is; E enters only through the gravity sag, which a gripper
  // rotation re-orients (the sag, and so that response, scales with 1/E).
  const auto rot = [](const Eigen::MatrixXd& J) { return J.rightCols<3>(); };
  const double diff = (rot(J10.J_sp) - rot(J1.J_sp)).norm() / rot(J1.J_sp).norm();
  const double diff_t = (J10.J_sp.leftCols<3>() - J1.J_sp.leftCols<3>()).norm() / J1.J_sp.leftCols<3>().norm();
  INFO("relative difference scale 10 vs 1: rotation columns " << diff << ", translation columns " << diff_t);
  CHECK(diff > 0.05);
  CHECK(diff_t < diff);  // the physics above: translation is (nearly) stiffness-free
}

TEST_CASE("scaled material scales E for tet kinds and stretch/bend for mass-spring kinds", "[bench][sim_jacobian]") {
  sim::Material m;
  const auto t = ScaledMaterial(m, sim::ObjectKind::kPaper, 3.0);
  CHECK(t.youngs_modulus == 3.0 * m.youngs_modulus);
  CHECK(t.stretch_stiffness == m.stretch_stiffness);
  const auto s = ScaledMaterial(m, sim::ObjectKind::kCloth, 0.1);
  CHECK(s.stretch_stiffness == Approx(0.1 * m.stretch_stiffness));
  CHECK(s.bend_stiffness == Approx(0.1 * m.bend_stiffness));
  CHECK(s.youngs_modulus == m.youngs_modulus);
  CHECK_THROWS_WITH(ScaledMaterial(m, sim::ObjectKind::kRope, 0.0), Catch::Contains("servo.sim_stiffness_scale = 0"));
}

TEST_CASE("node fit reproduces a lattice deformation through the bindings", "[bench][sim_jacobian]") {
  Cantilever c;
  const NodeFit fit(*c.model, c.p_u, SimJacobianOptions{}.regularisation);
  // A rigid translation of the points maps to the same translation of every node.
  const Vec3 t(0.01, -0.02, 0.005);
  const Points n = fit.Nodes(c.p_u.colwise() + t);
  CHECK(((n - c.model->RestNodes()).colwise() - t).cwiseAbs().maxCoeff() < 1e-9);
  // A smooth (affine) deformation is recovered on nodes that bind points (the margin nodes
  // are regularised), to well under the deformation's size.
  Mat3 A = Mat3::Identity();
  A(2, 0) = 0.2;
  const Points p = A * c.p_u;
  const Points nodes = fit.Nodes(p);
  const Points exact = A * c.model->RestNodes();
  const double err = (nodes - exact).colwise().norm().maxCoeff();
  const double size = (exact - c.model->RestNodes()).colwise().norm().maxCoeff();
  INFO("max node error " << err << " vs deformation " << size);
  CHECK(err < 0.5 * size);
  CHECK(fit.Nodes(c.p_u).isApprox(c.model->RestNodes()));
}

// `softbench jacobians` study keys numeric_checks / hessian_check (jacobians.h): bad entries
// are rejected while the file is parsed, before any episode runs.
TEST_CASE("jacobians study: numeric_checks and hessian_check are validated up front", "[bench][jacobians]") {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("softbench-jstudy-" + std::to_string(::getpid()) + ".yaml")).string();
  auto run = [&](const std::string& extra, const std::string& frames) {
    std::ofstream(path) << "study: t\nframes: \"" << frames << "\"\n" << extra
                        << "runs:\n  - {name: a, scenario: T2.1}\n";
    JacobiansCommandOptions o;
    o.scenario = path;
    o.out_dir = path + ".out";
    o.plots = false;
    return JacobiansCommand(o);
  };
  CHECK_THROWS_WITH(run("numeric_checks: [{stepp: 1e-4}]\n", "0"),
                    Catch::Contains("numeric_checks[]: unknown key 'stepp'"));
  CHECK_THROWS_WITH(run("numeric_checks: [{step: -1}]\n", "0"), Catch::Contains("numeric_checks") &&
                                                                    Catch::Contains("step"));
  CHECK_THROWS_WITH(run("numeric_checks: {step: 1e-4}\n", "0"), Catch::Contains("must be a list"));
  CHECK_THROWS_WITH(run("numeric_checks: [{max_iterations: lots}]\n", "0"),
                    Catch::Contains("max_iterations = lots: must be a number"));
  CHECK_THROWS_WITH(run("hessian_check: maybe\n", "0"), Catch::Contains("hessian_check = maybe: must be true or false"));
  // Keys and values of the wrong YAML kind name the field (not yaml-cpp's bad conversion).
  CHECK_THROWS_WITH(run("? [a, b]\n: 1\n", "0"), Catch::Contains("key [a, b]: expected a plain key name"));
  CHECK_THROWS_WITH(run("numeric_checks: [{? [s]: 1}]\n", "0"),
                    Catch::Contains("numeric_checks[]: key [s]: expected a plain key name"));
  CHECK_THROWS_WITH(run("twists: lots\n", "0"), Catch::Contains("twists = lots: must be an integer"));
  CHECK_THROWS_WITH(run("set: [{a: b}]\n", "0"), Catch::Contains("set[0] = {a: b}: must be a key=value string"));
  {
    std::ofstream(path) << "study: t\nruns:\n  - {name: a, scenario: T2.1}\n  - {name: [b], scenario: T2.1}\n";
    JacobiansCommandOptions o;
    o.scenario = path;
    o.out_dir = path + ".out";
    o.plots = false;
    o.frames = "x";
    CHECK_THROWS_WITH(JacobiansCommand(o), Catch::Contains("runs[1].name = [b]: must be a name"));
  }
  // Negative control: valid entries pass the parser and the run fails later, on the bad
  // --frames spec (so the checks above did not fail for an unrelated reason).
  CHECK_THROWS_WITH(run("numeric_checks: [{step: 1e-5, max_iterations: 100, tolerance: 1e-12}]\nhessian_check: true\n", "x"),
                    Catch::Contains("--frames = x"));
  std::filesystem::remove(path);
}
