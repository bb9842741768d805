// softbench_micro: one timed run per controller stage on a synthetic bent A4 sheet seen by a
// 424×240 depth camera (perf.h): crop + voxel filter, rigid ICP, two-way correspondences, the
// ARAP flip-flop, the whole tracker frame, every Jacobian variant, the control law and the
// servo step. Prints thread-CPU and wall medians; never judges them (no thresholds).
//   softbench_micro [--points N] [--lattice NX NY NZ] [--grippers M] [--reps R] [--no-numeric] [--tracking-only] [--servo-only] [--factorization NAME] [--smoke]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <exception>
#include <stdexcept>
#include <string>

#include "softbench/bench/perf.h"
#include "softbench/controller/jacobian_variants.h"

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  sb::bench::StageSceneSpec spec;  // the paper's sheet: 8×8×3, ~1000 points, 2 grippers
  sb::bench::StageOptions opt;
  auto numeric = [](const std::string& s) {
    return sb::servo::JacobianHas(sb::bench::StageJacobianVariant(s), sb::servo::kNumericSolve);
  };
  for (int a = 1; a < argc; ++a) {
    auto next = [&] { return a + 1 < argc ? std::atoi(argv[++a]) : -1; };
    if (!std::strcmp(argv[a], "--points")) spec.object_points = next();
    else if (!std::strcmp(argv[a], "--lattice")) for (int k = 0; k < 3; ++k) spec.lattice[k] = next();
    else if (!std::strcmp(argv[a], "--grippers")) spec.grippers = next();
    else if (!std::strcmp(argv[a], "--reps")) opt.reps = next(), opt.reps_numeric = std::max(1, opt.reps / 10);
    else if (!std::strcmp(argv[a], "--no-numeric")) std::erase_if(opt.jacobians, numeric);
    else if (!std::strcmp(argv[a], "--tracking-only")) opt.jacobians.clear(), opt.servo = false;
    else if (!std::strcmp(argv[a], "--servo-only")) opt.tracking = false, opt.jacobians = {"exact", "exact_sp"};
    else if (!std::strcmp(argv[a], "--factorization") && a + 1 < argc) opt.factorization = argv[++a];
    else if (!std::strcmp(argv[a], "--smoke")) spec.object_points = 200, spec.lattice = {5, 4, 2}, opt.reps = 1, opt.reps_numeric = 1;
    else {
      std::fprintf(stderr, "usage: softbench_micro [--points N] [--lattice NX NY NZ] [--grippers M] [--reps R] [--no-numeric] [--tracking-only] [--servo-only] [--factorization NAME] [--smoke]\n");
      return 2;
    }
  }
  try {
    const auto rows = sb::bench::RunStages(spec, opt);
    std::printf("# softbench_micro: sheet %d pts, lattice %dx%dx%d, %d grippers, 424x240 depth, H_rr %s; medians of %d (numeric %d)\n",
                spec.object_points, spec.lattice[0], spec.lattice[1], spec.lattice[2], spec.grippers, opt.factorization.c_str(),
                opt.reps, opt.reps_numeric);
    std::printf("%-32s %12s %12s %6s  %s\n", "stage", "cpu_ms", "wall_ms", "reps", "note");
    bool finite = true;
    for (const auto& r : rows) {
      std::printf("%-32s %12.4f %12.4f %6d  %s\n", r.stage.c_str(), r.t.cpu_ms, r.t.wall_ms, r.t.reps, r.note.c_str());
      finite = finite && std::isfinite(r.t.cpu_ms) && std::isfinite(r.t.wall_ms);
    }
    if (!finite) {
      std::printf("FAILED: a timing is not finite\n");
      return 1;
    }
    std::printf("ok\n");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "softbench_micro: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "softbench_micro: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
