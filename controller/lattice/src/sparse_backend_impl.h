#pragma once
// Private: the SuiteSparse backends, implemented in sparse_backend_suitesparse.cpp (the only
// translation unit of the lattice library that includes SuiteSparse).
#include <memory>

#include "softbench/lattice/sparse_backend.h"

namespace sb::lattice {

std::unique_ptr<SparseSolver> MakeCholmodSolver();
std::unique_ptr<SparseSolver> MakeKluSolver();
std::unique_ptr<SparseSolver> MakeUmfpackSolver();

}  // namespace sb::lattice
