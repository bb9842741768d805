// "paper-centred" Jacobian: the paper's §V-A construction (eq. 12–24, PaperHessian) with the two
// points where the printed equations depart from the derivative of the ARAP gradient read the
// way the derivation needs them:
//  * A_i and w_i on coordinates centred at node i (s_k − s_i over the one-ring K_i), so the
//    fitted infinitesimal rotation h_i ignores translations (the printed absolute coordinates
//    make the result depend on the frame's origin);
//  * Q built from the full 3-row blocks (w_ij/2)·(−[u]×)·M of h × u instead of their sum
//    copied into three identical rows.
// docs/paper-jacobian.md measures every reading against the true derivative at the ARAP
// equilibrium; this one is the closest on the sheet, the volume and the rope (the one-ring
// centroid as the centre comes second).
#include "softbench/servo/jacobian.h"
#include "softbench/servo/jacobian_paper.h"

namespace sb::servo::variants {

std::unique_ptr<JacobianProvider> PaperCentred(const lattice::LatticeModel& model, const NodePartition& p,
                                               const JacobianOptions&) {
  return MakePaperReadingJacobian(model, p, {PaperCoordinates::kNodeRelative, PaperRows::kFull}, "paper-centred");
}

}  // namespace sb::servo::variants
