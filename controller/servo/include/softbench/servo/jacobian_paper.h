#pragma once
/// The matrix H = L' − Q of paper eq. (21), built literally from eq. (12)–(20) (exposed so the
/// tests can compare it with an independent dense implementation of the equations).
#include <Eigen/SparseCore>

#include "softbench/lattice/arap.h"

namespace sb::servo {

/// s: current lattice s^c (3×nl) in the frame the caller uses (the result depends on its
/// origin, as in the paper); R: the tracker's rotations R^o_i. H is 3nl × 3nl, node-major.
/// Returns false if some A_iᵀA_i is singular.
bool PaperHessian(const lattice::LatticeModel& model, const Points& s, const lattice::Rotations& R,
                  Eigen::SparseMatrix<double>* H);

}  // namespace sb::servo
