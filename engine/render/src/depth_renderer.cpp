#include "softbench/render/depth_renderer.h"

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "gl_context.h"
#include "softbench/common/check.h"

namespace sb::render {
namespace {

// Camera-frame position is interpolated perspective-correctly; its z is affine in 3D, so the
// written value is the exact eye-space Z of the surface at the pixel centre (up to float).
constexpr const char* kFs = R"(#version 330 core
in vec3 p_C;
uniform uint mesh_id;
layout(location = 0) out float z;
layout(location = 1) out uint id;
void main() { z = p_C.z; id = mesh_id; })";

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const char* ToString(RenderStatus s) {
  switch (s) {
    case RenderStatus::kOk: return "ok";
    case RenderStatus::kNoValidPixels: return "no valid pixels";
  }
  return "?";
}

std::string RenderResult::BriefReport() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s: %d px valid, %d tris, draw %.2f ms, read %.2f ms", ToString(status), num_valid,
                num_triangles, draw_ms, readback_ms);
  return buf;
}

struct DepthRenderer::Impl {
  std::thread::id thread;
  GLuint prog = 0, vao = 0, vbo = 0, ebo = 0, fbo = 0, rb_z = 0, rb_id = 0, rb_depth = 0;
  GLint loc_P = -1, loc_X = -1, loc_id = -1;
  int w = 0, h = 0;
  std::vector<float> verts;  // upload scratch, reused

  Impl() {
    detail::EnsureContext();
    thread = std::this_thread::get_id();
    prog = detail::BuildProgram(detail::kCameraFrameVs, kFs);
    loc_P = glGetUniformLocation(prog, "P");
    loc_X = glGetUniformLocation(prog, "X_CM");
    loc_id = glGetUniformLocation(prog, "mesh_id");
    glGenVertexArrays(1, &vao);
    glGenBuffers(1, &vbo);
    glGenBuffers(1, &ebo);
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    glBindVertexArray(0);
  }
  ~Impl() {
    if (!detail::ContextAlive() || std::this_thread::get_id() != thread) return;  // context gone: nothing to free
    detail::EnsureContext();
    FreeTargets();
    glDeleteBuffers(1, &vbo);
    glDeleteBuffers(1, &ebo);
    glDeleteVertexArrays(1, &vao);
    glDeleteProgram(prog);
  }
  void FreeTargets() {
    if (fbo) glDeleteFramebuffers(1, &fbo);
    GLuint rbs[3] = {rb_z, rb_id, rb_depth};
    if (rb_z) glDeleteRenderbuffers(3, rbs);
    fbo = rb_z = rb_id = rb_depth = 0;
  }
  void EnsureTargets(int W, int H) {
    if (W == w && H == h && fbo) return;
    GLint max_rb = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
    if (W > max_rb) InvalidArgument("camera.width", W, "must be <= GL_MAX_RENDERBUFFER_SIZE = " + std::to_string(max_rb));
    if (H > max_rb) InvalidArgument("camera.height", H, "must be <= GL_MAX_RENDERBUFFER_SIZE = " + std::to_string(max_rb));
    FreeTargets();
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    GLuint rbs[3];
    glGenRenderbuffers(3, rbs);
    rb_z = rbs[0];
    rb_id = rbs[1];
    rb_depth = rbs[2];
    glBindRenderbuffer(GL_RENDERBUFFER, rb_z);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_R32F, W, H);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_z);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_id);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_R16UI, W, H);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, rb_id);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, W, H);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_depth);
    const GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    SB_CHECK_MSG(st == GL_FRAMEBUFFER_COMPLETE, "depth FBO incomplete: 0x" << std::hex << st);
    w = W;
    h = H;
  }
};

DepthRenderer::DepthRenderer() : impl_(std::make_unique<Impl>()) {}
DepthRenderer::~DepthRenderer() = default;

std::string DepthRenderer::GlInfo() const {
  detail::EnsureContext();
  const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(r ? r : "?") + " / " + (v ? v : "?");
}

RenderResult DepthRenderer::Render(const CameraIntrinsics& K, const Isometry3& X_WC,
                                   std::span<const MeshInstance> scene, DepthImage* out, bool want_ids) {
  SB_CHECK(out != nullptr);
  K.Validate();
  if (!X_WC.matrix().allFinite()) InvalidArgument("X_WC", "non-finite", "must be a finite pose");
  for (std::size_t i = 0; i < scene.size(); ++i) {
    detail::ValidateMesh(scene[i].mesh, scene[i].X_WM, "scene[" + std::to_string(i) + "]");
    if (scene[i].id == 0) InvalidArgument("scene[" + std::to_string(i) + "].id", 0, "must be >= 1 (0 = background)");
  }
  Impl& m = *impl_;
  SB_CHECK_MSG(std::this_thread::get_id() == m.thread, "DepthRenderer used on a thread other than its creator's");
  detail::EnsureContext();

  const auto t0 = std::chrono::steady_clock::now();
  m.EnsureTargets(K.width, K.height);
  RenderResult res;
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(want_ids ? 2 : 1, bufs);
  glViewport(0, 0, K.width, K.height);
  glDisable(GL_CULL_FACE);  // cloth is two-sided; the projection also mirrors the winding
  glDisable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  const GLfloat zero_f[4] = {0, 0, 0, 0};
  const GLuint zero_u[4] = {0, 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, zero_f);  // z = 0: no return
  if (want_ids) glClearBufferuiv(GL_COLOR, 1, zero_u);
  glClear(GL_DEPTH_BUFFER_BIT);

  glUseProgram(m.prog);
  float P[16];
  detail::ProjectionMatrix(K, P);
  glUniformMatrix4fv(m.loc_P, 1, GL_FALSE, P);
  glBindVertexArray(m.vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  const Isometry3 X_CW = X_WC.inverse();
  for (const MeshInstance& inst : scene) {
    const TriangleMesh& mesh = *inst.mesh;
    if (mesh.NumFaces() == 0 || mesh.NumVertices() == 0) continue;
    float X[16];
    detail::ToGl(X_CW * inst.X_WM, X);
    glUniformMatrix4fv(m.loc_X, 1, GL_FALSE, X);
    glUniform1ui(m.loc_id, inst.id);
    m.verts.resize(3 * static_cast<std::size_t>(mesh.NumVertices()));
    const double* src = mesh.V.data();
    for (std::size_t k = 0; k < m.verts.size(); ++k) m.verts[k] = static_cast<float>(src[k]);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.verts.size() * sizeof(float)), m.verts.data(),
                 GL_STREAM_DRAW);
    // Eigen::Matrix3Xi is column-major int32: exactly a GL_UNSIGNED_INT index list (indices checked >= 0).
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.F.size() * sizeof(int)), mesh.F.data(),
                 GL_STREAM_DRAW);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.F.size()), GL_UNSIGNED_INT, nullptr);
    res.num_triangles += mesh.NumFaces();
  }
  glBindVertexArray(0);
  glFinish();
  res.draw_ms = MsSince(t0);

  const auto t1 = std::chrono::steady_clock::now();
  out->Resize(K.width, K.height, want_ids);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  // Rows come back top-first because the projection maps image row v to GL row v.
  glReadPixels(0, 0, K.width, K.height, GL_RED, GL_FLOAT, out->z.data());
  if (want_ids) {
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glReadPixels(0, 0, K.width, K.height, GL_RED_INTEGER, GL_UNSIGNED_SHORT, out->id.data());
  }
  const GLenum err = glGetError();
  SB_CHECK_MSG(err == GL_NO_ERROR, "GL error 0x" << std::hex << err << " in DepthRenderer::Render");
  res.readback_ms = MsSince(t1);
  res.num_valid = out->CountValid();
  res.status = res.num_valid > 0 ? RenderStatus::kOk : RenderStatus::kNoValidPixels;
  return res;
}

}  // namespace sb::render
