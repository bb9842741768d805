#include "episode_scene.h"
#include "softbench/controller/jacobian_variants.h"

#include <chrono>

#include "softbench/render/primitives.h"
#include "softbench/sim/object_mesh.h"

namespace sb::bench {

namespace {
using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }
Vec3d A(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Vec3 BoxCentre(const Points& P) {
  const Aabb b = BoundingBox(P);
  return 0.5 * (b.min + b.max);
}
}  // namespace

Mat3 Rpy(const Vec3d& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Vec3::UnitZ()) * Eigen::AngleAxisd(rpy[1], Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy[0], Vec3::UnitX()))
      .toRotationMatrix();
}

sim::ObjectSpec MakeObjectSpec(const ObjectSpec& o, Vec3* centre_W) {
  sim::ObjectSpec spec = sim::DefaultSpec(sim::ParseObjectKind(o.kind));
  for (int i = 0; i < 3; ++i) {
    if (o.size[i] > 0) spec.size[i] = o.size[i];
    if (o.resolution[i] > 0) spec.nodes[i] = o.resolution[i];
  }
  auto& m = spec.material;
  if (o.stiffness.youngs_modulus > 0) m.youngs_modulus = o.stiffness.youngs_modulus;
  if (o.stiffness.poisson > 0) m.poisson_ratio = o.stiffness.poisson;
  if (o.stiffness.stretch > 0) m.stretch_stiffness = o.stiffness.stretch;
  if (o.stiffness.bending >= 0) m.bend_stiffness = o.stiffness.bending;
  if (o.density > 0) m.density = o.density;
  if (o.mass > 0) m.total_mass = o.mass;
  if (o.mass_damping >= 0) m.mass_damping = o.mass_damping;
  const Vec3 c = BoxCentre(sim::BuildObjectMesh(spec).rest_nodes_W);
  const Vec3 target = o.position ? V(*o.position) : c;
  Isometry3 place = Isometry3::Identity();
  place.linear() = Rpy(o.rpy);
  place.translation() = target - place.linear() * c;
  spec.X_WO = place * spec.X_WO;
  *centre_W = target;
  return spec;
}

void ResolveEngineDefaults(Scenario* s) {
  Vec3 c;
  const sim::ObjectSpec spec = MakeObjectSpec(s->object, &c);
  auto& o = s->object;
  for (int i = 0; i < 3; ++i) {
    o.size[i] = spec.size[i];
    o.resolution[i] = spec.nodes[i];
  }
  const auto& m = spec.material;
  o.stiffness.youngs_modulus = m.youngs_modulus;
  o.stiffness.poisson = m.poisson_ratio;
  o.stiffness.stretch = m.stretch_stiffness;
  o.stiffness.bending = m.bend_stiffness;
  o.density = m.density;
  o.mass = m.total_mass;
  o.mass_damping = m.mass_damping;
  o.position = A(c);
  if (s->sim.dt <= 0) s->sim.dt = sim::WorldOptions{}.dt;
  // Auto: the sim Jacobian costs 1 + 12·m settles, so it is reused for 20 frames (2/3 s).
  if (s->servo.jacobian_every == 0) s->servo.jacobian_every = (servo::JacobianHas(s->servo.jacobian, servo::kRunnerProvided) ? 20 : 1);
}

Scene::Scene(const Scenario& s) : s_(s) {
  spec_ = MakeObjectSpec(s_.object, &centre_W_);
  wopt_.dt = s_.sim.dt;
  wopt_.gravity_W = Vec3(0, 0, -s_.sim.gravity);
  wopt_.table.enabled = s_.table.enabled;
  wopt_.table.height = s_.table.height;
  wopt_.table.friction = s_.table.friction;
  frame_dt_ = 1.0 / s_.sim.control_rate;
  NewWorld(false);

  sim::SurfaceSampleOptions so;
  so.count = s_.object.surface_samples;
  so.seed = s_.seed;
  if (s_.object.surface_facing == "up") so.facing_W = Vec3::UnitZ();
  samples_ = world_->SampleRestSurface(so);
  p_u_ = world_->Evaluate(samples_);  // rest surface samples (before any step): p^u

  // Camera: D435 noise scaled by noise.scale.
  render::DepthCameraConfig cc;
  const auto& I = s_.camera.intrinsics;
  cc.K.width = I.width, cc.K.height = I.height, cc.K.fx = I.fx, cc.K.fy = I.fy, cc.K.cx = I.cx, cc.K.cy = I.cy;
  cc.K.near = I.near, cc.K.far = I.far;
  cc.K.Validate("camera.intrinsics");
  if (s_.camera.noise.enabled) {
    cc.noise = render::NoiseOptions::ForStream(cc.K);
    cc.noise.subpixel_rms *= s_.camera.noise.scale;
    cc.noise.dropout = s_.camera.noise.dropout;
  } else {
    cc.noise = render::NoiseOptions::Off();
  }
  cc.seed = s_.seed;
  cc.keep_ids = {1};  // the object's pixels: segmentation as in the paper's setup
  camera_.emplace(cc);
  K_ = cc.K;
  X_WC_ = LookAt(V(s_.camera.eye), V(s_.camera.target), V(s_.camera.up));
  gripper_box_ = render::MakeBox(Vec3(0.02, 0.02, 0.02));
  table_mesh_ = render::MakePlane(2.0, 2.0);
}

std::vector<Vec3> Scene::GraspOrigins(bool regrasp) const {
  const Mat3 R_WO = Rpy(s_.object.rpy);  // object axes in W (engine default frames are axis-aligned)
  std::vector<Vec3> o;
  for (const auto& g : s_.grippers) {
    const Vec3d p = regrasp && g.regrasp ? *g.regrasp : g.grasp;
    o.push_back(centre_W_ + R_WO * V(p));
  }
  return o;
}

void Scene::NewWorld(bool regrasp) {
  world_ = std::make_unique<sim::SimWorld>(spec_, wopt_);
  const auto origins = GraspOrigins(regrasp);
  for (size_t i = 0; i < s_.grippers.size(); ++i) {
    const auto& g = s_.grippers[i];
    sim::GripperSpec gs;
    gs.name = g.name;
    gs.X_WG.translation() = origins[i];
    if (g.k_nearest > 0)
      gs.grasp.k_nearest = g.k_nearest;
    else
      gs.grasp.radius = g.radius;
    world_->AddGripper(gs);
  }
}

std::vector<Isometry3> Scene::GripperPoses() const {
  std::vector<Isometry3> X;
  for (int g = 0; g < world_->NumGrippers(); ++g) X.push_back(world_->GripperPose(g));
  return X;
}

SceneFrame Scene::Step(const std::vector<Twist>& twists, std::uint64_t frame_index) {
  SceneFrame f;
  auto t = Clock::now();
  world_->SetAllGripperTwists(twists);
  f.step = s_.sim.mode == "quasi_static" ? world_->Command(twists, frame_dt_) : world_->Advance(frame_dt_);
  auto t1 = Clock::now();
  f.ms_sim = Ms(t, t1);
  if (f.step.status == sim::SimStatus::kDiverged) return f;

  // Render the object (id 1), the grippers as occluders, the table.
  const TriangleMesh surf = world_->SurfaceMesh();
  std::vector<render::MeshInstance> scene;
  scene.push_back({&surf, Isometry3::Identity(), 1});
  f.X_WG = GripperPoses();
  for (size_t g = 0; g < f.X_WG.size(); ++g)
    scene.push_back({&gripper_box_, f.X_WG[g], static_cast<std::uint16_t>(10 + g)});
  Isometry3 X_WT = Isometry3::Identity();
  X_WT.translation().z() = s_.table.height - 0.001;
  if (s_.table.enabled) scene.push_back({&table_mesh_, X_WT, 100});
  f.capture = camera_->Capture(X_WC_, scene, frame_index);
  f.ms_render = Ms(t1, Clock::now());
  return f;
}

}  // namespace sb::bench
