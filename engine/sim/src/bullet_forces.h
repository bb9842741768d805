#pragma once
// Private (includes Bullet). Custom deformable forces; docs/engine.md says why
// (damping, clamped springs). Each also adds its Jacobians to
// the assembled step matrix (step_matrix.h) that preconditions Bullet's CG.
#include <BulletSoftBody/btDeformableLagrangianForce.h>

#include <cmath>
#include <vector>

#include "softbench/sim/object_mesh.h"
#include "step_matrix.h"

namespace sb::sim::detail {

// Force type ids unused by Bullet 3.24 (it merges forces of the same type in addForce).
constexpr int kMassDampingForceType = 100;
constexpr int kClampedSpringForceType = 101;
constexpr int kTablePenaltyForceType = 102;

/// f = −c·m·v on free nodes. Bullet's m_cfg.drag is discarded in the implicit path, and
/// its own damping only damps relative motion, so a swinging body would take tens of
/// seconds to settle. Mass damping does not move equilibria.
class MassDampingForce : public btDeformableLagrangianForce, public StepCholeskyPreconditioner::Contributor {
 public:
  explicit MassDampingForce(btScalar c) : c_(c) {}
  void AddToStepMatrix(btScalar dt, StepMatrix& A) const override {  // dt·c·m
    for (int i = 0; i < m_softBodies[0]->m_nodes.size(); ++i) {
      const btSoftBody::Node& n = m_softBodies[0]->m_nodes[i];
      if (n.m_im > 0) A.AddToDiagonal(n.index, Eigen::Vector3d::Constant(dt * c_ / n.m_im));
    }
  }
  void addScaledForces(btScalar s, TVStack& f) override { addScaledDampingForce(s, f); }
  void addScaledExplicitForce(btScalar, TVStack&) override {}
  void addScaledDampingForce(btScalar s, TVStack& f) override {
    for (int b = 0; b < m_softBodies.size(); ++b)
      for (int i = 0; i < m_softBodies[b]->m_nodes.size(); ++i) {
        const btSoftBody::Node& n = m_softBodies[b]->m_nodes[i];
        if (n.m_im > 0) f[n.index] -= s * c_ * n.m_v / n.m_im;
      }
  }
  void addScaledDampingForceDifferential(btScalar s, const TVStack& dv, TVStack& df) override {
    for (int b = 0; b < m_softBodies.size(); ++b)
      for (int i = 0; i < m_softBodies[b]->m_nodes.size(); ++i) {
        const btSoftBody::Node& n = m_softBodies[b]->m_nodes[i];
        if (n.m_im > 0) df[n.index] -= s * c_ * dv[n.index] / n.m_im;
      }
  }
  void buildDampingForceDifferentialDiagonal(btScalar s, TVStack& d) override {
    for (int b = 0; b < m_softBodies.size(); ++b)
      for (int i = 0; i < m_softBodies[b]->m_nodes.size(); ++i) {
        const btSoftBody::Node& n = m_softBodies[b]->m_nodes[i];
        if (n.m_im > 0) d[n.index] -= btVector3(1, 1, 1) * (s * c_ / n.m_im);
      }
  }
  void addScaledElasticForceDifferential(btScalar, const TVStack&, TVStack&) override {}
  btDeformableLagrangianForceType getForceType() override {
    return static_cast<btDeformableLagrangianForceType>(kMassDampingForceType);
  }

 private:
  btScalar c_;
};

/// Springs with their own list (stretch ks, bending kb, along-link damping kd) and the
/// Gauss-Newton (clamped, SPD) Hessian: the stock btDeformableMassSpringForce uses the full
/// Hessian, whose geometric term is negative under compression, so CG meets negative
/// curvature and stiff springs explode (docs/engine.md). Forces are unchanged; only the
/// Newton matrix is made positive semi-definite.
class ClampedSpringForce : public btDeformableLagrangianForce, public StepCholeskyPreconditioner::Contributor {
 public:
  ClampedSpringForce(std::vector<Spring> springs, btScalar ks, btScalar kb, btScalar kd, bool bending_in_step_matrix)
      : springs_(std::move(springs)), ks_(ks), kb_(kb), kd_(kd), bending_in_step_matrix_(bending_in_step_matrix) {}

  // The differentials below as blocks: dt²·k·[(1 − geo) d dᵀ + geo I] (at q) and dt·kd·e eᵀ
  // (at x), on (a, a), (b, b) and minus on (a, b), (b, a). A sheet's bending links may be
  // left out (and out of the pattern): linking nodes two apart in 2-D, they made the cloth's
  // factor 1.6× dearer (callgrind) for kb/ks = 1 % of the stiffness; CG makes up for them in
  // two iterations. A chain's (the string's) add no fill and stay in.
  void AddToStepMatrix(btScalar dt, StepMatrix& A) const override {
    const auto& N = m_softBodies[0]->m_nodes;
    for (const Spring& sp : springs_) {
      if (sp.bending && !bending_in_step_matrix_) continue;
      const btSoftBody::Node& a = N[sp.a];
      const btSoftBody::Node& b = N[sp.b];
      Mat3d K = Mat3d::Zero();
      const btVector3 e = a.m_q - b.m_q;
      const btScalar len = e.norm();
      if (len > SIMD_EPSILON) {
        const Eigen::Vector3d d(e.x() / len, e.y() / len, e.z() / len);
        const btScalar geo = btMax(btScalar(0), (len - sp.rest_length) / len);
        K = (dt * dt * k(sp)) * ((1 - geo) * d * d.transpose() + geo * Mat3d::Identity());
      }
      const btVector3 ex = b.m_x - a.m_x;
      if (ex.norm() > SIMD_EPSILON) {
        const btVector3 u = ex.normalized();
        const Eigen::Vector3d dir(u.x(), u.y(), u.z());
        K += (dt * kd_) * dir * dir.transpose();
      }
      A.Block(A.BlockId(a.index, a.index)) += K;
      A.Block(A.BlockId(b.index, b.index)) += K;
      A.Block(A.BlockId(a.index, b.index)) -= K;
      A.Block(A.BlockId(b.index, a.index)) -= K;
    }
  }

  void addScaledForces(btScalar s, TVStack& f) override {
    addScaledDampingForce(s, f);
    addScaledExplicitForce(s, f);
  }
  void addScaledExplicitForce(btScalar s, TVStack& f) override {
    const auto& N = m_softBodies[0]->m_nodes;
    for (const Spring& sp : springs_) {
      const btSoftBody::Node& a = N[sp.a];
      const btSoftBody::Node& b = N[sp.b];
      const btVector3 d = b.m_q - a.m_q;
      const btScalar len = d.norm();
      if (len <= SIMD_EPSILON) continue;
      const btVector3 fa = s * k(sp) * (len - sp.rest_length) / len * d;
      f[a.index] += fa;
      f[b.index] -= fa;
    }
  }
  void addScaledDampingForce(btScalar s, TVStack& f) override {
    const auto& N = m_softBodies[0]->m_nodes;
    for (const Spring& sp : springs_) {
      const btSoftBody::Node& a = N[sp.a];
      const btSoftBody::Node& b = N[sp.b];
      const btVector3 e = b.m_x - a.m_x;
      if (e.norm() <= SIMD_EPSILON) continue;
      const btVector3 dir = e.normalized();
      const btVector3 fa = s * kd_ * (b.m_v - a.m_v).dot(dir) * dir;
      f[a.index] += fa;
      f[b.index] -= fa;
    }
  }
  void addScaledDampingForceDifferential(btScalar s, const TVStack& dv, TVStack& df) override {
    const auto& N = m_softBodies[0]->m_nodes;
    for (const Spring& sp : springs_) {
      const btSoftBody::Node& a = N[sp.a];
      const btSoftBody::Node& b = N[sp.b];
      const btVector3 e = b.m_x - a.m_x;
      if (e.norm() <= SIMD_EPSILON) continue;
      const btVector3 dir = e.normalized();
      const btVector3 dfa = s * kd_ * (dv[b.index] - dv[a.index]).dot(dir) * dir;
      df[a.index] += dfa;
      df[b.index] -= dfa;
    }
  }
  void buildDampingForceDifferentialDiagonal(btScalar s, TVStack& d) override {
    const auto& N = m_softBodies[0]->m_nodes;
    for (const Spring& sp : springs_) {
      const btSoftBody::Node& a = N[sp.a];
      const btSoftBody::Node& b = N[sp.b];
      const btVector3 e = b.m_x - a.m_x;
      if (e.norm() <= SIMD_EPSILON) continue;
      const btVector3 dir = e.normalized();
      const btVector3 dd = s * kd_ * dir * dir;
      if (a.m_im > 0) d[a.index] -= dd;
      if (b.m_im > 0) d[b.index] -= dd;
    }
  }
  void addScaledElasticForceDifferential(btScalar s, const TVStack& dx, TVStack& df) override {
    const auto& N = m_softBodies[0]->m_nodes;
    for (const Spring& sp : springs_) {
      const btSoftBody::Node& a = N[sp.a];
      const btSoftBody::Node& b = N[sp.b];
      const btVector3 e = a.m_q - b.m_q;
      const btScalar len = e.norm();
      if (len <= SIMD_EPSILON) continue;
      const btVector3 d = e / len;
      const btVector3 dxd = dx[a.index] - dx[b.index];
      const btScalar kk = s * k(sp);
      const btScalar geo = btMax(btScalar(0), (len - sp.rest_length) / len);  // the clamp
      const btVector3 dfa = -kk * d.dot(dxd) * d + kk * geo * d.dot(dxd) * d - kk * geo * dxd;
      df[a.index] += dfa;
      df[b.index] -= dfa;
    }
  }
  double totalElasticEnergy(btScalar) override {
    const auto& N = m_softBodies[0]->m_nodes;
    double e = 0;
    for (const Spring& sp : springs_) {
      const btScalar len = (N[sp.b].m_q - N[sp.a].m_q).norm();
      e += 0.5 * k(sp) * (len - sp.rest_length) * (len - sp.rest_length);
    }
    return e;
  }
  btDeformableLagrangianForceType getForceType() override {
    return static_cast<btDeformableLagrangianForceType>(kClampedSpringForceType);
  }

 private:
  btScalar k(const Spring& sp) const { return sp.bending ? kb_ : ks_; }
  std::vector<Spring> springs_;
  btScalar ks_, kb_, kd_;
  bool bending_in_step_matrix_;
};

/// Table contact as an implicit, smoothed penalty force on free nodes near the plane z = h:
///   normal   f_z = k·w·softplus((h − q_z)/w)   (≈ k·(h − q_z) when penetrating; smooth, so
///                                            one Newton step does not chatter between
///                                            "in contact" and "free" as a kinked penalty
///                                            did: measured ±2 cm/s vertical jitter)
///   friction f_t = −μ·f_n·v_t / (|v_t| + ε)  (regularised Coulomb, coefficient lagged)
/// Replaces Bullet's rigid-soft SDF contact, which exploded (free-node speeds of 1e3–1e5
/// m/s within 10 steps) as soon as a gripper dragged the tet rope across the table.
class TablePenaltyForce : public btDeformableLagrangianForce, public StepCholeskyPreconditioner::Contributor {
 public:
  TablePenaltyForce(btScalar height, btScalar k, btScalar w, btScalar mu, btScalar eps)
      : h_(height), k_(k), w_(w), mu_(mu), eps_(eps) {}
  void AddToStepMatrix(btScalar dt, StepMatrix& A) const override {  // dt·c_friction in x, y; dt²·k_n in z
    for (int i = 0; i < Nodes().size(); ++i) {
      const btSoftBody::Node& n = Nodes()[i];
      if (n.m_im <= 0) continue;
      const btScalar c = dt * Friction(n);
      A.AddToDiagonal(n.index, Eigen::Vector3d(c, c, dt * dt * NormalStiffness(n.m_q.z())));
    }
  }
  void addScaledForces(btScalar s, TVStack& f) override {
    addScaledExplicitForce(s, f);
    addScaledDampingForce(s, f);
  }
  void addScaledExplicitForce(btScalar s, TVStack& f) override {
    for (int i = 0; i < Nodes().size(); ++i) {
      const btSoftBody::Node& n = Nodes()[i];
      if (n.m_im > 0) f[n.index].setZ(f[n.index].z() + s * Normal(n.m_q.z()));
    }
  }
  void addScaledElasticForceDifferential(btScalar s, const TVStack& dx, TVStack& df) override {
    for (int i = 0; i < Nodes().size(); ++i) {
      const btSoftBody::Node& n = Nodes()[i];
      if (n.m_im > 0) df[n.index].setZ(df[n.index].z() - s * NormalStiffness(n.m_q.z()) * dx[n.index].z());
    }
  }
  void addScaledDampingForce(btScalar s, TVStack& f) override {
    for (int i = 0; i < Nodes().size(); ++i) {
      const btSoftBody::Node& n = Nodes()[i];
      const btScalar c = Friction(n);
      if (c > 0) f[n.index] -= s * c * Tangential(n.m_v);
    }
  }
  void addScaledDampingForceDifferential(btScalar s, const TVStack& dv, TVStack& df) override {
    for (int i = 0; i < Nodes().size(); ++i) {
      const btSoftBody::Node& n = Nodes()[i];
      const btScalar c = Friction(n);
      if (c > 0) df[n.index] -= s * c * Tangential(dv[n.index]);
    }
  }
  void buildDampingForceDifferentialDiagonal(btScalar s, TVStack& d) override {
    for (int i = 0; i < Nodes().size(); ++i) {
      const btSoftBody::Node& n = Nodes()[i];
      const btScalar c = Friction(n);
      if (c > 0) d[n.index] -= btVector3(s * c, s * c, 0);
    }
  }
  btDeformableLagrangianForceType getForceType() override {
    return static_cast<btDeformableLagrangianForceType>(kTablePenaltyForceType);
  }

 private:
  const btAlignedObjectArray<btSoftBody::Node>& Nodes() const { return m_softBodies[0]->m_nodes; }
  static btVector3 Tangential(const btVector3& v) { return btVector3(v.x(), v.y(), 0); }
  btScalar Normal(btScalar z) const {
    const btScalar u = (h_ - z) / w_;
    if (u < -40) return 0;
    return k_ * w_ * (u > 40 ? u : std::log1p(std::exp(u)));
  }
  btScalar NormalStiffness(btScalar z) const {  // −∂f_z/∂z = k·sigmoid(u)
    const btScalar u = (h_ - z) / w_;
    if (u < -40) return 0;
    return k_ / (1 + std::exp(-u));
  }
  // friction coefficient μ·f_n/(|v_t| + ε) [N·s/m], from the state at the start of the step
  btScalar Friction(const btSoftBody::Node& n) const {
    if (n.m_im <= 0) return 0;
    return mu_ * Normal(n.m_q.z()) / (Tangential(n.m_vn).norm() + eps_);
  }
  btScalar h_, k_, w_, mu_, eps_;
};

}  // namespace sb::sim::detail
