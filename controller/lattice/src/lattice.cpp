// Implementation pending (owner: lattice/tracking). Kept compilable so the tree configures.
#include "softbench/lattice/lattice.h"
