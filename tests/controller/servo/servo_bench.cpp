// Micro-benchmark of the Jacobian variants and the servo step (std::chrono medians).
//   servo_bench           full run: rope 15×3×3, sheet 8×8×3, volume 8×4×4; 1, 2, 4 grippers
//   servo_bench --smoke   tiny run (ctest smoke test)
//   --no-numeric          skip the (slow) numeric columns and the error tables
//   --wall                wall-clock instead of thread-CPU medians
//   --only NAME           one lattice (rope, sheet or volume)
// The first table times each variant on one static shape (exact: ExactSolver::kDirect, so a
// repeated call costs what a fresh one does). The trajectory table times the servo step on a
// closed loop (ARAP plant, 30 Hz, default gains and speed caps) where the shape changes every
// frame, for the old direct solver and the default refine solver on the same frames.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>

#include "arap_plant.h"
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

struct Frame {
  Points s;
  lattice::Rotations R;
  std::vector<Isometry3> X_WG;
  double time;
};

// Frames of a closed loop on the ARAP plant: start bent (0.6 rad), servo towards the rest
// shape at 30 Hz with the direct solver.
std::vector<Frame> RecordTrajectory(const lattice::LatticeModel& model, const Scene& sc, const NodePartition& p,
                                    int frames) {
  ArapPlant plant(model, sc);
  const Equilibrium eq = MakeEquilibrium(model, sc, Deform::kBent, 0.6);
  std::vector<Twist> toward(sc.X_WG.size());  // drive the plant to the bent start pose
  for (int k = 0; k < 10; ++k) {
    for (size_t l = 0; l < toward.size(); ++l) {
      const Isometry3 d = plant.X_WG()[l].inverse() * eq.X_WG[l];
      const Eigen::AngleAxisd aa(d.linear());
      toward[l].v = plant.X_WG()[l].linear() * d.translation() / double(10 - k);
      toward[l].w = plant.X_WG()[l].linear() * (aa.angle() * aa.axis()) / double(10 - k);
    }
    plant.Apply(toward, 1.0);
  }
  ServoOptions so;
  so.jacobian_options.exact.solver = ExactSolver::kDirect;
  ShapeServo servo(model, p, so);
  const Points target = model.RestNodes();
  std::vector<Frame> out;
  const double dt = 1.0 / 30.0;
  for (int k = 0; k < frames; ++k) {
    out.push_back({plant.s(), plant.R(), plant.X_WG(), k * dt});
    ServoInput si;
    si.s = &out.back().s;
    si.R = &out.back().R;
    si.X_WG = out.back().X_WG;
    si.target = &target;
    si.time = out.back().time;
    plant.Apply(servo.Step(si).twists, dt);
  }
  return out;
}

// Servo step (J_sp + control) over the recorded frames, direct vs refine, same frames and
// order; also the largest relative difference of J_sp between the two solvers.
int TrajectoryTable(const std::vector<Shape>& shapes, const std::vector<int>& grippers, int frames) {
  std::printf("\n# servo step on a %d-frame closed-loop trajectory (ARAP plant, 30 Hz); thread-CPU ms per frame\n"
              "# (median | mean), Hz = 1000/mean; refine: mean refinement steps, share of frames refactored;\n"
              "# dJ = max over frames of |J_sp(refine) - J_sp(direct)|_F / |J_sp(direct)|_F\n",
              frames);
  std::printf("%-7s %2s | %8s %8s %8s | %8s %8s %8s | %6s %6s %6s | %8s | %9s\n", "lattice", "m", "dir_med", "dir_mean",
              "dir_Hz", "ref_med", "ref_mean", "ref_Hz", "steps", "refac", "speedup", "dJ", "rmse_mm");
  int failures = 0;
  for (Shape sh : shapes) {
    const lattice::LatticeModel model = MakeLattice(sh);
    for (int m : grippers) {
      const Scene sc = MakeGrippers(model, m, 8);
      const NodePartition p = MakePartition(model, sc.gripped, {}, true);
      const std::vector<Frame> fr = RecordTrajectory(model, sc, p, frames);
      const Points target = model.RestNodes();
      auto run = [&](ExactSolver solver, std::vector<double>* ms, std::vector<Eigen::MatrixXd>* J, double* steps,
                     double* refac) {
        ExactJacobianOptions eo;
        eo.compute_jsg = false;
        eo.solver = solver;
        auto jac = MakeExactJacobian(model, p, eo);
        const JacobianProvider* raw = jac.get();
        ShapeServo servo(model, p, ServoOptions{}, std::move(jac));
        *steps = *refac = 0.0;
        for (const Frame& f : fr) {
          ServoInput si;
          si.s = &f.s;
          si.R = &f.R;
          si.X_WG = f.X_WG;
          si.target = &target;
          si.time = f.time;
          ServoResult r;
          ms->push_back(MedianMs(1, [&] { r = servo.Step(si); }));
          if (r.jacobian_status != JacobianStatus::kOk) ++failures;
          ExactSolveStats st;
          GetExactSolveStats(*raw, &st);
          *steps += st.refinements;
          *refac += st.refactored ? 1.0 : 0.0;
          J->push_back(servo.LastJacobian().J_sp);
        }
        *steps /= fr.size();
        *refac /= fr.size();
      };
      std::vector<double> td, tr;
      std::vector<Eigen::MatrixXd> Jd, Jr;
      double sd, fd, sr, frr;
      run(ExactSolver::kDirect, &td, &Jd, &sd, &fd);
      run(ExactSolver::kRefine, &tr, &Jr, &sr, &frr);
      double dJ = 0.0;
      for (size_t k = 0; k < Jd.size(); ++k) dJ = std::max(dJ, RelErr(Jr[k], Jd[k]));
      auto med = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
      };
      auto mean = [](const std::vector<double>& v) {
        double a = 0.0;
        for (double x : v) a += x;
        return a / v.size();
      };
      const double rmse = LatticeRmse(fr.back().s, target, p.servoed);
      std::printf("%-7s %2d | %8.3f %8.3f %8.0f | %8.3f %8.3f %8.0f | %6.2f %6.2f %6.2f | %8.1e | %9.2f\n", Name(sh), m,
                  med(td), mean(td), 1e3 / mean(td), med(tr), mean(tr), 1e3 / mean(tr), sr, frr, mean(td) / mean(tr), dJ,
                  rmse * 1e3);
    }
  }
  return failures;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // line-buffered: progress visible when redirected
  bool smoke = false, skip_numeric = false;
  std::string only;  // --only rope|sheet|volume
  for (int a = 1; a < argc; ++a) {
    smoke = smoke || std::strcmp(argv[a], "--smoke") == 0;
    g_wall = g_wall || std::strcmp(argv[a], "--wall") == 0;
    skip_numeric = skip_numeric || std::strcmp(argv[a], "--no-numeric") == 0;
    if (std::strcmp(argv[a], "--only") == 0 && a + 1 < argc) only = argv[++a];
  }
  std::vector<Shape> shapes = smoke ? std::vector<Shape>{Shape::kVolume}
                                    : std::vector<Shape>{Shape::kRope, Shape::kSheet, Shape::kVolume};
  if (!only.empty())
    shapes.erase(std::remove_if(shapes.begin(), shapes.end(), [&](Shape s) { return only != Name(s); }), shapes.end());
  const std::vector<int> grippers = smoke ? std::vector<int>{1} : std::vector<int>{1, 2, 4};
  const int reps = smoke ? 1 : 31;
  const int reps_numeric = smoke ? 1 : 1;
  std::printf("# Jacobian cost [ms, %s], medians of %d (numeric: %d run); full servoing, bent equilibrium, 8 "
              "nodes/gripper\n# step = ShapeServo::Step (exact J_sp + control law); ctrl = control law alone\n",
              g_wall ? "wall" : "thread CPU", reps, reps_numeric);
  std::printf("# exsp_smp = exact_sp with the simplicial LDLT factorisation (the earlier solver); smp/sn = its cost "
              "over the default supernodal one's\n");
  std::printf("%-7s %2s | %8s %8s %8s %8s %6s %9s %7s %12s %12s | %8s %8s %8s | %6s %6s\n", "lattice", "m", "paper",
              "exact", "exact_sp", "exsp_smp", "smp/sn", "laplacian", "dimrig", "numeric_sp", "numeric_sg", "step",
              "step_Hz", "ctrl_Hz", "sg/ex", "sp/exsp");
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
      ExactJacobianOptions ed;
      ed.solver = ExactSolver::kDirect;
      const double exact = cost(MakeExactJacobian(model, p, ed), reps);
      ExactJacobianOptions eo = ed;
      eo.compute_jsg = false;
      const double exact_sp = cost(MakeExactJacobian(model, p, eo), reps);
      ExactJacobianOptions es = eo;
      es.factorization = ExactFactorization::kSimplicial;
      const double exact_sp_simplicial = cost(MakeExactJacobian(model, p, es), reps);
      const double lap = cost(MakeLaplacianJacobian(model, p), reps);
      const double dr = cost(MakeDiminishingRigidityJacobian(model, p), reps);
      NumericJacobianOptions no;
      no.per_node = false;
      const double num_sp = skip_numeric ? 0.0 : cost(MakeNumericJacobian(model, p, no), reps_numeric);
      const double num_sg = smoke || skip_numeric ? 0.0 : cost(MakeNumericJacobian(model, p), reps_numeric);
      // Servo step = Jacobian (exact, J_sp only) + control law.
      ServoOptions sdirect;
      sdirect.jacobian_options.exact.solver = ExactSolver::kDirect;
      ShapeServo servo(model, p, sdirect);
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
      std::printf("%-7s %2d | %8.3f %8.3f %8.3f %8.3f %6.2f %9.3f %7.3f %12.1f %12.1f | %8.3f %8.0f %8.0f | %6.0f %6.0f\n",
                  Name(sh), m, paper, exact, exact_sp, exact_sp_simplicial, exact_sp_simplicial / exact_sp, lap, dr,
                  num_sp, num_sg, step, 1e3 / step, 1e3 / ctrl, num_sg / exact, num_sp / exact_sp);
    }
  }
  failures += TrajectoryTable(shapes, grippers, smoke ? 4 : 40);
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
