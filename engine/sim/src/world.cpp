#include "softbench/sim/world.h"

#include <BulletSoftBody/btDeformableGravityForce.h>
#include <BulletSoftBody/btDeformableLinearElasticityForce.h>
#include <BulletSoftBody/btDeformableMultiBodyConstraintSolver.h>
#include <BulletSoftBody/btDeformableMultiBodyDynamicsWorld.h>
#include <BulletSoftBody/btDeformableNeoHookeanForce.h>
#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <set>
#include <sstream>

#include "bullet_forces.h"
#include "bullet_solver.h"
#include "softbench/common/check.h"

namespace sb::sim {
namespace {

btVector3 Bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
Vec3 Eig(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }

struct Gripper {
  std::string name;
  Isometry3 X_WG = Isometry3::Identity();
  Isometry3 X_WG_next = Isometry3::Identity();
  Twist V_WG;
  std::vector<int> nodes;
  Points p_GN;  // grasped nodes in G
};

}  // namespace

// ---- option validation ------------------------------------------------------------------

void TableOptions::Validate(const std::string& p) const {
  if (!std::isfinite(height)) InvalidArgument(p + ".height", height, "must be finite");
  if (!(friction >= 0.0) || !std::isfinite(friction)) InvalidArgument(p + ".friction", friction, "must be >= 0");
  if (!(margin >= 0.0 && margin < 0.1)) InvalidArgument(p + ".margin", margin, "must be in [0, 0.1) m");
  if (!(stiffness > 0.0) || !std::isfinite(stiffness)) InvalidArgument(p + ".stiffness", stiffness, "must be > 0");
  if (!(slip_speed > 0.0)) InvalidArgument(p + ".slip_speed", slip_speed, "must be > 0");
}

void DivergenceOptions::Validate(const std::string& p) const {
  if (!(max_speed > 0.0)) InvalidArgument(p + ".max_speed", max_speed, "must be > 0");
  if (!(max_extent_factor > 1.0)) InvalidArgument(p + ".max_extent_factor", max_extent_factor, "must be > 1");
  if (!(max_inverted_fraction >= 0.0 && max_inverted_fraction < 1.0))
    InvalidArgument(p + ".max_inverted_fraction", max_inverted_fraction, "must be in [0, 1)");
}

void WorldOptions::Validate(const std::string& p) const {
  if (!(dt > 0.0 && dt <= 1.0)) InvalidArgument(p + ".dt", dt, "must be in (0, 1] s");
  if (!gravity_W.allFinite()) InvalidArgument(p + ".gravity_W", gravity_W.transpose(), "must be finite");
  if (!(cg_tolerance > 0.0 && cg_tolerance < 1.0)) InvalidArgument(p + ".cg_tolerance", cg_tolerance, "must be in (0, 1)");
  if (cg_max_iterations < 0) InvalidArgument(p + ".cg_max_iterations", cg_max_iterations, "must be >= 0 (0 = per object)");
  table.Validate(p + ".table");
  divergence.Validate(p + ".divergence");
}

int WorldOptions::CgIterationsFor(ObjectKind kind) const {
  if (cg_max_iterations > 0) return cg_max_iterations;
  return kind == ObjectKind::kRope || kind == ObjectKind::kPaper ? 300 : 100;
}

void SettleOptions::Validate(const std::string& p) const {
  if (!(speed_tol > 0.0)) InvalidArgument(p + ".speed_tol", speed_tol, "must be > 0");
  if (hold_steps < 1) InvalidArgument(p + ".hold_steps", hold_steps, "must be >= 1");
  if (!(window >= 0.0)) InvalidArgument(p + ".window", window, "must be >= 0");
  if (!(window_tol > 0.0)) InvalidArgument(p + ".window_tol", window_tol, "must be > 0");
  if (!(max_time > 0.0)) InvalidArgument(p + ".max_time", max_time, "must be > 0");
}

void GraspSelector::Validate(const std::string& p) const {
  if (k_nearest < 0) InvalidArgument(p + ".k_nearest", k_nearest, "must be >= 0");
  if (!(radius >= 0.0) || !std::isfinite(radius)) InvalidArgument(p + ".radius", radius, "must be finite and >= 0");
}

std::string ToString(SimStatus s) {
  switch (s) {
    case SimStatus::kOk: return "ok";
    case SimStatus::kNotSettled: return "not_settled";
    case SimStatus::kDiverged: return "diverged";
  }
  return "?";
}

std::string StepResult::BriefReport() const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: %d steps (%.3f s), v_max %.2e m/s", ToString(status).c_str(), steps, sim_time,
                max_speed);
  std::string s = buf;
  if (!message.empty()) s += " — " + message;
  return s;
}

// ---- the world --------------------------------------------------------------------------

struct SimWorld::Impl {
  ObjectSpec spec;
  WorldOptions opt;
  ObjectMesh mesh;

  std::unique_ptr<btSoftBodyRigidBodyCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<detail::TunableDeformableSolver> deformable_solver;
  std::unique_ptr<btDeformableMultiBodyConstraintSolver> constraint_solver;
  std::unique_ptr<btDeformableMultiBodyDynamicsWorld> world;
  std::unique_ptr<btSoftBody> body;
  std::vector<std::unique_ptr<btDeformableLagrangianForce>> forces;
  std::unique_ptr<detail::StepCholeskyPreconditioner> preconditioner;

  std::vector<Gripper> grippers;
  std::vector<int> holder;  // per node: gripper id or −1
  Points x, v;              // last finite state (what the truth accessors return)
  Points x_new, v_new;      // scratch, sized once
  double rest_radius = 0.0;
  // String tube frame at node 0, parallel-transported in TIME (a string has no twist DOF):
  // rigid motions without twist about its first segment then move the tube rigidly.
  Vec3 tube_t0 = Vec3::UnitX(), tube_n0 = Vec3::UnitZ();
  SimStatus status = SimStatus::kOk;
  std::string diverged_message;
  double t = 0.0;
  long steps = 0;
  long own_steps = 0;  // steps of this world (steps also counts those of a cloned source)

  Impl(const ObjectSpec& s, const WorldOptions& o) : spec(s), opt(o) {
    opt.Validate();
    mesh = BuildObjectMesh(spec);  // validates spec
    Build();
  }

  ~Impl() {
    if (world) {
      if (body) world->removeSoftBody(body.get());
    }
    world.reset();  // before the solvers, forces and bodies it points to
  }

  void Build() {
    const int N = mesh.NumNodes();
    collision_config = std::make_unique<btSoftBodyRigidBodyCollisionConfiguration>();
    dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    deformable_solver = std::make_unique<detail::TunableDeformableSolver>();
    constraint_solver = std::make_unique<btDeformableMultiBodyConstraintSolver>();
    constraint_solver->setDeformableSolver(deformable_solver.get());
    world = std::make_unique<btDeformableMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                                 constraint_solver.get(), collision_config.get(),
                                                                 deformable_solver.get());
    const btVector3 g = Bt(opt.gravity_W);
    world->setGravity(g);
    world->getWorldInfo().m_gravity = g;  // rigid bodies only; deformables get a gravity force
    world->getWorldInfo().m_sparsesdf.Initialize();
    world->setImplicit(true);       // calibrated stiffness needs implicit Euler ...
    world->setUseProjection(true);  // ... with projection (docs/engine.md)
    world->setLineSearch(false);    // line search can freeze a tet rope
    deformable_solver->SetNewton(1, 1e-4);
    deformable_solver->SetKrylov(opt.CgIterationsFor(spec.kind), opt.cg_tolerance, opt.cg_tolerance * 1e-2);

    std::vector<btVector3> X(N);
    std::vector<btScalar> m(N);
    for (int i = 0; i < N; ++i) {
      X[i] = Bt(mesh.rest_nodes_W.col(i));
      m[i] = mesh.node_mass[i];
    }
    body = std::make_unique<btSoftBody>(&world->getWorldInfo(), N, X.data(), m.data());
    btSoftBody* psb = body.get();
    const bool tet = IsTetKind(spec.kind);
    if (tet) {
      for (int t = 0; t < mesh.NumTets(); ++t)
        psb->appendTetra(mesh.tets(0, t), mesh.tets(1, t), mesh.tets(2, t), mesh.tets(3, t));
    }
    // Links: our forces do not use them, but Bullet's contact code builds its node tree
    // bottom-up from link adjacency and never terminates without it (measured: a hang in
    // btSoftBody::rebuildNodeTree once the table enables SDF contact).
    std::set<std::pair<int, int>> edges;
    {
      auto edge = [&](int a, int b) { edges.insert({std::min(a, b), std::max(a, b)}); };
      for (int t = 0; t < mesh.NumTets(); ++t)
        for (int i = 0; i < 4; ++i)
          for (int j = i + 1; j < 4; ++j) edge(mesh.tets(i, t), mesh.tets(j, t));
      for (const Spring& sp : mesh.springs) edge(sp.a, sp.b);
      for (const auto& [a, b] : edges) psb->appendLink(a, b, nullptr, false);
    }
    if (!mesh.surface_node.empty()) {  // faces for contact; string has none
      const auto& F = mesh.rest_surface_W.F;
      const Eigen::Index nf = spec.kind == ObjectKind::kCloth ? F.cols() / 2 : F.cols();
      for (Eigen::Index f = 0; f < nf; ++f)
        psb->appendFace(mesh.surface_node[F(0, f)], mesh.surface_node[F(1, f)], mesh.surface_node[F(2, f)]);
    }
    psb->setActivationState(DISABLE_DEACTIVATION);  // else it sleeps and ignores grippers
    psb->m_sleepingThreshold = 0;
    psb->getCollisionShape()->setMargin(0.003);  // default 0.25 m (no contacts are used)
    psb->m_cfg.drag = 0;
    psb->m_cfg.collisions = 0;  // no Bullet contact: the table is a penalty force
    world->addSoftBody(psb);
    // Nothing collides (collisions = 0, no rigid bodies), so the node tree Bullet refits
    // every step is unused: measured 8 % (foam block) to 16 % (rope) of a step. Without a
    // root the refit is skipped; bounds come from the nodes.
    psb->m_ndbvt.clear();
    for (int i = 0; i < N; ++i) psb->m_nodes[i].m_leaf = nullptr;
    if (tet) {
      psb->initializeDmInverse();
      psb->m_tetraScratches.resize(psb->m_tetras.size());
      psb->m_tetraScratchesTn.resize(psb->m_tetras.size());
    }

    AddForce(std::make_unique<btDeformableGravityForce>(g));
    const Material& mat = spec.material;
    detail::StepMatrixTerms terms;
    const bool bending_in_step_matrix = spec.kind != ObjectKind::kCloth;
    if (tet) {
      const double E = mat.youngs_modulus, nu = mat.poisson_ratio;
      const double mu = E / (2 * (1 + nu)), lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
      if (mat.model == ElasticModel::kLinearElasticity)
        AddForce(std::make_unique<btDeformableLinearElasticityForce>(mu, lambda, 0.0, mat.elastic_damping));
      else  // Smith et al.'s stable NH linearises to (¾μ, λ − ⅝μ): invert that (docs/engine.md)
        AddForce(std::make_unique<btDeformableNeoHookeanForce>(4.0 / 3.0 * mu, lambda + 5.0 / 6.0 * mu, 0.0));
      // the preconditioner takes NH as its linearisation, i.e. LE with (μ, λ), undamped
      terms = {true, mu, lambda, 0.0, mat.model == ElasticModel::kLinearElasticity ? mat.elastic_damping : 0.0};
    } else {
      AddForce(std::make_unique<detail::ClampedSpringForce>(mesh.springs, mat.stretch_stiffness, mat.bend_stiffness,
                                                            mat.spring_damping, bending_in_step_matrix));
    }
    if (mat.mass_damping > 0) AddForce(std::make_unique<detail::MassDampingForce>(mat.mass_damping));

    if (opt.table.enabled)
      AddForce(std::make_unique<detail::TablePenaltyForce>(opt.table.height + opt.table.margin, opt.table.stiffness,
                                                          1e-4, opt.table.friction, opt.table.slip_speed));
    if (opt.cg_preconditioner == CgPreconditioner::kStepCholesky) {
      std::set<std::pair<int, int>> pattern = edges;  // the sheet's bending links are left out (bullet_forces.h)
      for (const Spring& sp : mesh.springs)
        if (sp.bending && !bending_in_step_matrix) pattern.erase({std::min(sp.a, sp.b), std::max(sp.a, sp.b)});
      preconditioner = std::make_unique<detail::StepCholeskyPreconditioner>(
          psb, terms, std::vector<std::pair<int, int>>(pattern.begin(), pattern.end()));
      for (const auto& f : forces)
        if (const auto* c = dynamic_cast<const detail::StepCholeskyPreconditioner::Contributor*>(f.get()))
          preconditioner->AddContributor(c);
      deformable_solver->SetPreconditioner(preconditioner.get());
    }

    holder.assign(N, -1);
    x = mesh.rest_nodes_W;
    v = Points::Zero(3, N);
    x_new.resize(3, N);
    v_new.resize(3, N);
    const Vec3 c = x.rowwise().mean();
    rest_radius = (x.colwise() - c).colwise().norm().maxCoeff();
    if (spec.kind == ObjectKind::kString) {
      tube_t0 = (x.col(1) - x.col(0)).normalized();
      Eigen::Index ax;
      tube_t0.cwiseAbs().minCoeff(&ax);  // same choice as the rest tube's default
      tube_n0 = (Vec3::Unit(ax) - Vec3::Unit(ax).dot(tube_t0) * tube_t0).normalized();
    }
  }

  void TransportTubeFrame() {
    const Vec3 d = x.col(1) - x.col(0);
    if (!(d.norm() > 1e-12)) return;
    const Vec3 t = d.normalized();
    tube_n0 = Eigen::Quaterniond::FromTwoVectors(tube_t0, t) * tube_n0;
    tube_n0 = tube_n0 - tube_n0.dot(t) * t;
    tube_n0 = tube_n0.norm() > 1e-12 ? Vec3(tube_n0.normalized()) : Vec3(t.unitOrthogonal());
    tube_t0 = t;
  }

  void AddForce(std::unique_ptr<btDeformableLagrangianForce> f) {
    world->addForce(body.get(), f.get());
    forces.push_back(std::move(f));
  }

  btSoftBody::Node& node(int i) { return body->m_nodes[i]; }

  void SetHeld(int i, bool held) { body->setMass(i, held ? 0.0 : mesh.node_mass[i]); }

  // One step of dt. Grasped nodes get the velocity that lands them on their targets and
  // are snapped exactly afterwards (m_im = 0 makes them projection constraints).
  void Step(bool move_grippers) {
    const double dt = opt.dt;
    for (Gripper& g : grippers) {
      g.X_WG_next = move_grippers ? IntegrateTwist(g.X_WG, g.V_WG, dt) : g.X_WG;
      for (size_t k = 0; k < g.nodes.size(); ++k) {
        btSoftBody::Node& n = node(g.nodes[k]);
        const btVector3 vel = (Bt(g.X_WG_next * g.p_GN.col(k)) - n.m_x) / dt;
        n.m_v = vel;
        n.m_vn = vel;
      }
    }
    world->stepSimulation(dt, 1, dt);  // NOT stepSimulation(dt): its fixed step is 1/60 s
    for (Gripper& g : grippers) {
      g.X_WG = g.X_WG_next;
      for (size_t k = 0; k < g.nodes.size(); ++k) {
        btSoftBody::Node& n = node(g.nodes[k]);
        n.m_x = Bt(g.X_WG * g.p_GN.col(k));
        n.m_q = n.m_x;
      }
    }
    t += dt;
    ++steps;
    ++own_steps;
    ReadBack();
  }

  void ReadBack() {
    const int N = mesh.NumNodes();
    for (int i = 0; i < N; ++i) {
      x_new.col(i) = Eig(node(i).m_x);
      v_new.col(i) = Eig(node(i).m_v);
    }
    std::string why;
    if (!x_new.allFinite() || !v_new.allFinite()) {
      why = "non-finite node position or velocity";
    } else {
      double vmax = 0;
      for (int i = 0; i < N; ++i)
        if (holder[i] < 0) vmax = std::max(vmax, v_new.col(i).norm());
      const Vec3 c = x_new.rowwise().mean();
      const double extent = (x_new.colwise() - c).colwise().norm().maxCoeff();
      const double max_extent = opt.divergence.max_extent_factor * rest_radius + 0.1;
      std::ostringstream os;
      if (vmax > opt.divergence.max_speed) {
        os << "free-node speed " << vmax << " m/s > divergence.max_speed " << opt.divergence.max_speed;
      } else if (extent > max_extent) {
        os << "node " << extent << " m from the centroid > " << max_extent << " m (runaway)";
      } else if (mesh.NumTets() > 0) {
        int inverted = 0;
        for (int k = 0; k < mesh.NumTets(); ++k)
          if (SignedTetVolume(x_new.col(mesh.tets(0, k)), x_new.col(mesh.tets(1, k)), x_new.col(mesh.tets(2, k)),
                              x_new.col(mesh.tets(3, k))) <= 0)
            ++inverted;
        const double frac = double(inverted) / mesh.NumTets();
        if (frac > opt.divergence.max_inverted_fraction)
          os << inverted << " of " << mesh.NumTets() << " tets inverted > divergence.max_inverted_fraction "
             << opt.divergence.max_inverted_fraction;
      }
      why = os.str();
    }
    if (!why.empty()) {
      status = SimStatus::kDiverged;
      diverged_message = "diverged at t = " + std::to_string(t) + " s: " + why;
      return;  // x, v keep the last finite state
    }
    x.swap(x_new);
    v.swap(v_new);
    if (spec.kind == ObjectKind::kString) TransportTubeFrame();
  }

  double MaxFreeSpeed() const {
    double vmax = 0;
    for (int i = 0; i < mesh.NumNodes(); ++i)
      if (holder[i] < 0) vmax = std::max(vmax, v.col(i).norm());
    return vmax;
  }

  StepResult Diverged(StepResult r) const {
    r.status = SimStatus::kDiverged;
    r.message = diverged_message;
    r.max_speed = MaxFreeSpeed();
    return r;
  }

  void CheckGripper(int g) const {
    if (g < 0 || g >= static_cast<int>(grippers.size()))
      InvalidArgument("gripper", g, "no such gripper (have " + std::to_string(grippers.size()) + ")");
  }

  std::vector<int> Select(const std::string& name, const Isometry3& X_WG, const GraspSelector& s) const {
    const std::string field = "gripper '" + name + "'.grasp";
    s.Validate(field);
    const int N = mesh.NumNodes();
    std::vector<int> out;
    const Vec3 o = X_WG.translation();
    if (!s.node_ids.empty()) {
      for (int i : s.node_ids) {
        if (i < 0 || i >= N) InvalidArgument(field + ".node_ids[]", i, "must be in [0, " + std::to_string(N) + ")");
        out.push_back(i);
      }
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
    } else if (s.k_nearest > 0) {
      if (s.k_nearest > N) InvalidArgument(field + ".k_nearest", s.k_nearest, "exceeds the node count " + std::to_string(N));
      out.resize(N);
      std::iota(out.begin(), out.end(), 0);
      // ties broken by index: deterministic
      std::stable_sort(out.begin(), out.end(),
                       [&](int a, int b) { return (x.col(a) - o).squaredNorm() < (x.col(b) - o).squaredNorm(); });
      out.resize(s.k_nearest);
      std::sort(out.begin(), out.end());
    } else if (s.radius > 0) {
      for (int i = 0; i < N; ++i)
        if ((x.col(i) - o).norm() <= s.radius) out.push_back(i);
      if (out.empty()) {
        std::ostringstream os;
        os << "grasps no node: none within the radius of the gripper origin (" << o.transpose() << ") m";
        InvalidArgument(field + ".radius", s.radius, os.str());
      }
    }
    for (int i : out)
      if (holder[i] >= 0 && grippers[holder[i]].name != name)
        InvalidArgument(field, "node " + std::to_string(i), "already held by gripper '" + grippers[holder[i]].name + "'");
    return out;
  }

  void GraspNodes(int g, const GraspSelector& s) {
    Gripper& G = grippers[g];
    std::vector<int> sel = Select(G.name, G.X_WG, s);
    ReleaseNodes(g);
    G.nodes = sel;
    G.p_GN.resize(3, static_cast<Eigen::Index>(sel.size()));
    const Isometry3 X_GW = G.X_WG.inverse();
    for (size_t k = 0; k < sel.size(); ++k) {
      G.p_GN.col(k) = X_GW * x.col(sel[k]);
      holder[sel[k]] = g;
      SetHeld(sel[k], true);
    }
  }

  void ReleaseNodes(int g) {
    Gripper& G = grippers[g];
    for (int i : G.nodes) {
      holder[i] = -1;
      SetHeld(i, false);
    }
    G.nodes.clear();
    G.p_GN.resize(3, 0);
  }

  // Copies the full dynamic state (node fields Bullet carries between steps) of `o`.
  void CopyStateFrom(const Impl& o) {
    SB_CHECK(o.mesh.NumNodes() == mesh.NumNodes());
    grippers = o.grippers;
    holder = o.holder;
    for (int i = 0; i < mesh.NumNodes(); ++i) {
      const btSoftBody::Node& s = o.body->m_nodes[i];
      btSoftBody::Node& d = node(i);
      d.m_x = s.m_x;
      d.m_q = s.m_q;
      d.m_v = s.m_v;
      d.m_vn = s.m_vn;
      d.m_f = s.m_f;
      d.m_splitv = s.m_splitv;
      SetHeld(i, holder[i] >= 0);
    }
    if (preconditioner && o.preconditioner) preconditioner->CopyFrom(*o.preconditioner);  // the kept factor
    x = o.x;
    v = o.v;
    tube_t0 = o.tube_t0;
    tube_n0 = o.tube_n0;
    status = o.status;
    diverged_message = o.diverged_message;
    t = o.t;
    steps = o.steps;
  }
};

SimWorld::SimWorld(const ObjectSpec& object, const WorldOptions& options)
    : impl_(std::make_unique<Impl>(object, options)) {}
SimWorld::SimWorld(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SimWorld::~SimWorld() = default;
SimWorld::SimWorld(SimWorld&&) noexcept = default;
SimWorld& SimWorld::operator=(SimWorld&&) noexcept = default;

std::unique_ptr<SimWorld> SimWorld::Clone() const { return CloneWithMaterial(impl_->spec.material); }

std::unique_ptr<SimWorld> SimWorld::CloneWithMaterial(const Material& material) const {
  ObjectSpec s = impl_->spec;
  s.material = material;
  auto impl = std::make_unique<Impl>(s, impl_->opt);
  impl->CopyStateFrom(*impl_);
  return std::unique_ptr<SimWorld>(new SimWorld(std::move(impl)));
}

int SimWorld::AddGripper(const GripperSpec& spec) {
  if (!spec.X_WG.matrix().allFinite()) InvalidArgument("gripper '" + spec.name + "'.X_WG", "non-finite", "must be finite");
  for (const auto& g : impl_->grippers)
    if (g.name == spec.name) InvalidArgument("gripper.name", spec.name, "must be unique");
  spec.grasp.Validate("gripper '" + spec.name + "'.grasp");
  Gripper g;
  g.name = spec.name;
  g.X_WG = g.X_WG_next = spec.X_WG;
  g.p_GN.resize(3, 0);
  impl_->grippers.push_back(g);
  const int id = static_cast<int>(impl_->grippers.size()) - 1;
  const auto& s = spec.grasp;
  if (!s.node_ids.empty() || s.k_nearest > 0 || s.radius > 0) {
    try {
      impl_->GraspNodes(id, s);
    } catch (...) {
      impl_->grippers.pop_back();
      throw;
    }
  }
  return id;
}

void SimWorld::Grasp(int gripper, const GraspSelector& selector) {
  impl_->CheckGripper(gripper);
  const auto& s = selector;
  if (s.node_ids.empty() && s.k_nearest == 0 && s.radius == 0)
    InvalidArgument("gripper '" + impl_->grippers[gripper].name + "'.grasp", "empty", "selects no node (set node_ids, k_nearest or radius)");
  impl_->GraspNodes(gripper, selector);
}

void SimWorld::Release(int gripper) {
  impl_->CheckGripper(gripper);
  impl_->ReleaseNodes(gripper);
}

void SimWorld::SetGripperPose(int gripper, const Isometry3& X_WG) {
  impl_->CheckGripper(gripper);
  auto& g = impl_->grippers[gripper];
  if (!g.nodes.empty())
    InvalidArgument("gripper '" + g.name + "'.pose", "teleport", "not allowed while holding " + std::to_string(g.nodes.size()) + " nodes");
  g.X_WG = g.X_WG_next = X_WG;
}

void SimWorld::SetGripperTwist(int gripper, const Twist& V_WG) {
  impl_->CheckGripper(gripper);
  if (!V_WG.IsFinite()) InvalidArgument("gripper '" + impl_->grippers[gripper].name + "'.twist", "non-finite", "must be finite");
  impl_->grippers[gripper].V_WG = V_WG;
}

void SimWorld::SetAllGripperTwists(const std::vector<Twist>& V_WG) {
  if (V_WG.size() != impl_->grippers.size())
    InvalidArgument("twists.size", V_WG.size(), "must equal the gripper count " + std::to_string(impl_->grippers.size()));
  for (size_t i = 0; i < V_WG.size(); ++i) SetGripperTwist(static_cast<int>(i), V_WG[i]);
}

int SimWorld::NumGrippers() const { return static_cast<int>(impl_->grippers.size()); }
const std::string& SimWorld::GripperName(int g) const { impl_->CheckGripper(g); return impl_->grippers[g].name; }
Isometry3 SimWorld::GripperPose(int g) const { impl_->CheckGripper(g); return impl_->grippers[g].X_WG; }
Twist SimWorld::GripperTwist(int g) const { impl_->CheckGripper(g); return impl_->grippers[g].V_WG; }
const std::vector<int>& SimWorld::GraspedNodes(int g) const { impl_->CheckGripper(g); return impl_->grippers[g].nodes; }
const Points& SimWorld::GraspOffsets(int g) const { impl_->CheckGripper(g); return impl_->grippers[g].p_GN; }

StepResult SimWorld::Advance(double duration) {
  if (!(duration >= 0.0) || !std::isfinite(duration)) InvalidArgument("advance.duration", duration, "must be >= 0");
  StepResult r;
  if (impl_->status == SimStatus::kDiverged) return impl_->Diverged(r);
  const long n = std::max(1L, std::lround(duration / impl_->opt.dt));
  for (long k = 0; k < n; ++k) {
    impl_->Step(true);
    ++r.steps;
    r.sim_time += impl_->opt.dt;
    if (impl_->status == SimStatus::kDiverged) return impl_->Diverged(r);
  }
  r.max_speed = impl_->MaxFreeSpeed();
  return r;
}

StepResult SimWorld::Settle(const SettleOptions& so) {
  so.Validate();
  StepResult r;
  Impl& I = *impl_;
  if (I.status == SimStatus::kDiverged) return I.Diverged(r);
  const double dt = I.opt.dt;
  const int W = std::max(1, static_cast<int>(std::lround(so.window / dt)));
  const long max_steps = std::max(1L, static_cast<long>(std::ceil(so.max_time / dt)));
  std::vector<Points> ring(static_cast<size_t>(W + 1), I.x);  // x at the last W+1 steps
  int hold = 0;
  for (long s = 1; s <= max_steps; ++s) {
    I.Step(false);
    ++r.steps;
    r.sim_time += dt;
    if (I.status == SimStatus::kDiverged) return I.Diverged(r);
    r.max_speed = I.MaxFreeSpeed();
    hold = r.max_speed < so.speed_tol ? hold + 1 : 0;
    ring[static_cast<size_t>(s % (W + 1))] = I.x;
    if (s >= W && hold >= so.hold_steps) {
      const Points& old = ring[static_cast<size_t>((s - W) % (W + 1))];
      r.window_motion = (I.x - old).colwise().norm().maxCoeff();
      if (r.window_motion < so.window_tol) return r;  // settled
    }
  }
  r.status = SimStatus::kNotSettled;
  std::ostringstream os;
  os << "not settled after " << so.max_time << " s: v_max " << r.max_speed << " m/s (tol " << so.speed_tol
     << "), window motion " << r.window_motion << " m (tol " << so.window_tol << ")";
  r.message = os.str();
  return r;
}

StepResult SimWorld::Command(const std::vector<Twist>& V_WG, double duration, const SettleOptions& settle) {
  settle.Validate();
  SetAllGripperTwists(V_WG);
  StepResult a = Advance(duration);
  for (auto& g : impl_->grippers) g.V_WG = Twist{};
  if (!a.ok()) return a;
  StepResult b = Settle(settle);
  b.steps += a.steps;
  b.sim_time += a.sim_time;
  return b;
}

SimStatus SimWorld::status() const { return impl_->status; }
double SimWorld::time() const { return impl_->t; }
long SimWorld::steps() const { return impl_->steps; }
int SimWorld::NumNodes() const { return impl_->mesh.NumNodes(); }
const ObjectSpec& SimWorld::spec() const { return impl_->spec; }
const WorldOptions& SimWorld::options() const { return impl_->opt; }
const ObjectMesh& SimWorld::mesh() const { return impl_->mesh; }
const Points& SimWorld::NodePositions() const { return impl_->x; }
const Points& SimWorld::NodeVelocities() const { return impl_->v; }
double SimWorld::MaxFreeSpeed() const { return impl_->MaxFreeSpeed(); }

SolverStats SimWorld::solver_stats() const {
  const detail::KrylovCounts c = impl_->deformable_solver->counts();
  SolverStats s;
  s.steps = impl_->own_steps;
  s.cg_solves = c.solves;
  s.cg_iterations = c.iterations;
  s.cg_capped = c.capped;
  s.factorizations = c.factorizations;
  s.cg_cap = impl_->opt.CgIterationsFor(impl_->spec.kind);
  return s;
}

TriangleMesh SimWorld::SurfaceMesh() const {
  const Impl& I = *impl_;
  if (I.spec.kind == ObjectKind::kString)
    return TubeAroundPolyline(I.x, 0.5 * I.spec.size.y(), I.spec.tube_sides, &I.tube_n0);
  TriangleMesh m;
  m.F = I.mesh.rest_surface_W.F;
  m.V.resize(3, static_cast<Eigen::Index>(I.mesh.surface_node.size()));
  for (size_t k = 0; k < I.mesh.surface_node.size(); ++k) m.V.col(k) = I.x.col(I.mesh.surface_node[k]);
  return m;
}

std::vector<SurfaceSample> SimWorld::SampleRestSurface(const SurfaceSampleOptions& opt) const {
  return SampleSurface(impl_->mesh.rest_surface_W, opt);
}

Points SimWorld::Evaluate(const std::vector<SurfaceSample>& samples) const {
  return EvaluateSamples(SurfaceMesh(), samples);
}

void SimWorld::SetNodeState(const Points& x_W, const Points& v_W) {
  Impl& I = *impl_;
  const int N = I.mesh.NumNodes();
  if (x_W.cols() != N || v_W.cols() != N)
    InvalidArgument("node_state.cols", x_W.cols(), "must equal the node count " + std::to_string(N));
  if (!x_W.allFinite() || !v_W.allFinite()) InvalidArgument("node_state", "non-finite", "must be finite");
  for (int i = 0; i < N; ++i) {
    if (I.holder[i] >= 0) continue;  // grasped nodes stay on their grippers
    btSoftBody::Node& n = I.node(i);
    n.m_x = n.m_q = Bt(x_W.col(i));
    n.m_v = n.m_vn = Bt(v_W.col(i));
  }
  I.ReadBack();  // an injected state is checked like a step result
}

}  // namespace sb::sim
