#pragma once
/// The matrix H = L' − Q of paper eq. (21), built from eq. (12)–(20) (exposed so the tests can
/// compare it with an independent dense implementation of the equations), under the readings
/// of §V-A that docs/paper-jacobian.md measures. The default reading is the literal one (the
/// "paper" variant); "paper-centred" is {kNodeRelative, kFull}.
#include <Eigen/SparseCore>
#include <memory>
#include <string>

#include "softbench/lattice/arap.h"
#include "softbench/servo/partition.h"

namespace sb::servo {

class JacobianProvider;

/// Which coordinates build A_i (eq. 13) and w_i (eq. 14) on the one-ring K_i = {i} ∪ N_i.
enum class PaperCoordinates {
  kAbsolute,          ///< as printed: s^c_k in the caller's frame (depends on its origin)
  kNodeRelative,      ///< s^c_k − s^c_i, and w_k − w_i (a rigid translation fits no rotation)
  kCentroidRelative,  ///< s^c_k − centroid of K_i (then M_i annihilates translations of w_i)
};
/// How the rotation term enters Q (eq. 16–19).
enum class PaperRows {
  kSummed,  ///< as printed: the three components of h × u summed into one row, copied 3 times
  kFull,    ///< the 3-row block (w_ij/2)·∂(h × u)/∂w = (w_ij/2)·(−[u]×)·M
};
struct PaperReading {
  PaperCoordinates coordinates = PaperCoordinates::kAbsolute;
  PaperRows rows = PaperRows::kSummed;
};
const char* ToString(PaperCoordinates c);
const char* ToString(PaperRows r);

/// s: current lattice s^c (3×nl) in the frame the caller uses (with kAbsolute the result
/// depends on its origin, as in the paper); R: the tracker's rotations R^o_i in that frame.
/// H is 3nl × 3nl, node-major. Returns false if some A_iᵀA_i is singular.
bool PaperHessian(const lattice::LatticeModel& model, const Points& s, const lattice::Rotations& R,
                  Eigen::SparseMatrix<double>* H, const PaperReading& reading = {});

/// A provider named `name` computing eq. (24) from PaperHessian under `reading` (the
/// "paper" variant is MakePaperJacobian: the default reading).
std::unique_ptr<JacobianProvider> MakePaperReadingJacobian(const lattice::LatticeModel& model, const NodePartition& p,
                                                           const PaperReading& reading, std::string name);

}  // namespace sb::servo
