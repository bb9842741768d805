// Micro-benchmark of the Jacobian variants and the servo step (std::chrono medians).
//   servo_bench           full run: rope 15×3×3, sheet 8×8×3, volume 8×4×4; 1, 2, 4 grippers
//   servo_bench --smoke   tiny run (ctest smoke test)
//   --no-numeric          skip the (slow) numeric columns and the error tables
//   --wall                wall-clock instead of thread-CPU medians
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "servo_fixtures.h"
#include "softbench/servo/jacobian.h"
#include "softbench/servo/servo.h"

using namespace sb;
using namespace sb::servo;
using namespace sb::servo::testing;

namespace {

// Thread CPU time [ms]: on the shared 2-core CI host (load ~7) wall time mostly measures
// the other processes; CPU time of this thread is what the method costs.
double CpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

bool g_wall = false;

template <typename F>
double MedianMs(int reps, F&& f) {
  std::vector<double> t;
  for (int k = 0; k < reps; ++k) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = CpuMs();
    f();
    t.push_back(g_wall ? std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count()
                       : CpuMs() - c0);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // line-buffered: progress visible when redirected
  bool smoke = false, skip_numeric = false;
  for (int a = 1; a < argc; ++a) {
    smoke = smoke || std::strcmp(argv[a], "--smoke") == 0;
    g_wall = g_wall || std::strcmp(argv[a], "--wall") == 0;
    skip_numeric = skip_numeric || std::strcmp(argv[a], "--no-numeric") == 0;
  }
  const std::vector<Shape> shapes = smoke ? std::vector<Shape>{Shape::kVolume}
                                          : std::vector<Shape>{Shape::kRope, Shape::kSheet, Shape::kVolume};
  const std::vector<int> grippers = smoke ? std::vector<int>{1} : std::vector<int>{1, 2, 4};
  const int reps = smoke ? 1 : 31;
  const int reps_numeric = smoke ? 1 : 1;
  std::printf("# Jacobian cost [ms, %s], medians of %d (numeric: %d run); full servoing, bent equilibrium, 8 "
              "nodes/gripper\n# step = ShapeServo::Step (exact J_sp + control law); ctrl = control law alone\n",
              g_wall ? "wall" : "thread CPU", reps, reps_numeric);
  std::printf("%-7s %2s | %8s %8s %8s %9s %7s %12s %12s | %8s %8s %8s | %6s %6s\n", "lattice", "m", "paper", "exact",
              "exact_sp", "laplacian", "dimrig", "numeric_sp", "numeric_sg", "step", "step_Hz", "ctrl_Hz", "sg/ex", "sp/exsp");
  int failures = 0;
  for (Shape sh : shapes) {
    const lattice::LatticeModel model = MakeLattice(sh);
    for (int m : grippers) {
      const Scene sc = MakeGrippers(model, m, 8);
      const Equilibrium eq = MakeEquilibrium(model, sc, Deform::kBent, 0.6);
      const NodePartition p = MakePartition(model, sc.gripped, {}, true);
      JacobianInput in;
      in.s = &eq.s;
      in.R = &eq.R;
      in.X_WG = eq.X_WG;
      auto cost = [&](std::unique_ptr<JacobianProvider> J, int n) {
        JacobianResult r;
        const double ms = MedianMs(n, [&] { r = J->Compute(in); });
        if (r.status != JacobianStatus::kOk) ++failures;
        return ms;
      };
      const double paper = cost(MakePaperJacobian(model, p), reps);
      const double exact = cost(MakeExactJacobian(model, p), reps);
      ExactJacobianOptions eo;
      eo.compute_jsg = false;
      const double exact_sp = cost(MakeExactJacobian(model, p, eo), reps);
      const double lap = cost(MakeLaplacianJacobian(model, p), reps);
      const double dr = cost(MakeDiminishingRigidityJacobian(model, p), reps);
      NumericJacobianOptions no;
      no.per_node = false;
      const double num_sp = skip_numeric ? 0.0 : cost(MakeNumericJacobian(model, p, no), reps_numeric);
      const double num_sg = smoke || skip_numeric ? 0.0 : cost(MakeNumericJacobian(model, p), reps_numeric);
      // Servo step = Jacobian (exact, J_sp only) + control law.
      ShapeServo servo(model, p, ServoOptions{});
      const Points target = model.RestNodes();
      ServoInput si;
      si.s = &eq.s;
      si.R = &eq.R;
      si.X_WG = eq.X_WG;
      si.target = &target;
      const double step = MedianMs(reps, [&] { servo.Step(si); });
      const JacobianResult Jsp = MakeExactJacobian(model, p, eo)->Compute(in);
      Eigen::VectorXd e(Jsp.J_sp.rows());
      for (size_t a = 0; a < p.servoed.size(); ++a) e.segment<3>(3 * a) = eq.s.col(p.servoed[a]) - target.col(p.servoed[a]);
      const double ctrl = MedianMs(reps, [&] { ComputeCommand(Jsp.J_sp, e, 1.0, ControlOptions{}); });
      std::printf("%-7s %2d | %8.3f %8.3f %8.3f %9.3f %7.3f %12.1f %12.1f | %8.3f %8.0f %8.0f | %6.0f %6.0f\n",
                  Name(sh), m, paper, exact, exact_sp, lap, dr, num_sp, num_sg, step, 1e3 / step, 1e3 / ctrl,
                  num_sg / exact, num_sp / exact_sp);
    }
  }
  if (!smoke && !skip_numeric) {
    std::printf("\n# relative Frobenius error vs numeric (J_sg per gripped DOF | J_sp), 2 grippers\n");
    for (Shape sh : shapes) {
      const lattice::LatticeModel model = MakeLattice(sh);
      const Scene sc = MakeGrippers(model, 2, 8);
      for (Deform d : {Deform::kBent, Deform::kTwisted}) {
        const Equilibrium eq = MakeEquilibrium(model, sc, d);
        const NodePartition p = MakePartition(model, sc.gripped, {}, true);
        JacobianInput in;
        in.s = &eq.s;
        in.R = &eq.R;
        in.X_WG = eq.X_WG;
        const JacobianResult num = MakeNumericJacobian(model, p)->Compute(in);
        std::printf("%-7s %-8s", Name(sh), Name(d));
        for (const char* name : {"exact", "paper", "laplacian", "diminishing-rigidity"}) {
          const JacobianResult r = MakeJacobian(name, model, p)->Compute(in);
          std::printf(" | %s %.2e %.2e", name, RelErr(r.J_sg, num.J_sg), RelErr(r.J_sp, num.J_sp));
        }
        std::printf("\n");
      }
    }
    std::printf("\n# paper: translation dependence (sheet, bent); J_sg rel. error vs numeric with the scene shifted by t\n");
    const lattice::LatticeModel model = MakeLattice(Shape::kSheet);
    const Scene sc = MakeGrippers(model, 2, 8);
    const Equilibrium eq = MakeEquilibrium(model, sc, Deform::kBent);
    const NodePartition p = MakePartition(model, sc.gripped, {}, true);
    JacobianInput in;
    in.s = &eq.s;
    in.R = &eq.R;
    in.X_WG = eq.X_WG;
    const JacobianResult num = MakeNumericJacobian(model, p)->Compute(in);
    const JacobianResult base = MakePaperJacobian(model, p)->Compute(in);
    for (double t : {0.0, 0.6, 1.0, 3.0}) {
      Equilibrium sh = eq;
      const Vec3 shift(0.0, 0.0, t);
      sh.s.colwise() += shift;
      for (auto& X : sh.X_WG) X.translation() += shift;
      JacobianInput is = in;
      is.s = &sh.s;
      is.X_WG = sh.X_WG;
      const JacobianResult r = MakePaperJacobian(model, p)->Compute(is);
      std::printf("shift z %.1f m: paper vs numeric %.3f, paper vs paper@0 %.3f\n", t, RelErr(r.J_sg, num.J_sg),
                  RelErr(r.J_sg, base.J_sg));
    }
  }
  std::printf("%s\n", failures ? "FAILED: some Jacobian reported a non-ok status" : "ok");
  return failures ? 1 : 0;
}
