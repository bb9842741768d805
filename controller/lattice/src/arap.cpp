// Implementation pending (owner: servo/Jacobians). Kept compilable so the tree configures.
#include "softbench/lattice/arap.h"
