#include "softbench/render/figure_renderer.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "gl_context.h"
#include "softbench/common/check.h"

namespace sb::render {
namespace {

// Flat Lambert shading with a headlight: the face normal comes from screen-space derivatives of
// the camera-frame position, so meshes need no normals; |cos| makes it two-sided.
constexpr const char* kFs = R"(#version 330 core
in vec3 p_C;
uniform vec4 colour;
uniform int shade;
out vec4 frag;
void main() {
  vec3 c = colour.rgb;
  if (shade != 0) {
    vec3 n = normalize(cross(dFdx(p_C), dFdy(p_C)));
    float l = abs(dot(n, normalize(p_C)));
    c *= 0.3 + 0.7 * l;
  }
  frag = vec4(c, colour.a);
})";

}  // namespace

void FigureOptions::Validate(const std::string& p) const {
  if (supersample < 1 || supersample > 4) InvalidArgument(p + ".supersample", supersample, "must be in [1, 4]");
  if (!((background.array() >= 0).all() && (background.array() <= 1).all()))
    InvalidArgument(p + ".background", background.transpose(), "components must be in [0, 1]");
}

CameraIntrinsics FigureIntrinsics(int width, int height, double hfov_deg, double near, double far) {
  if (!(hfov_deg > 0 && hfov_deg < 179)) InvalidArgument("figure.hfov_deg", hfov_deg, "must be in (0, 179)");
  CameraIntrinsics K;
  K.width = width;
  K.height = height;
  K.fx = K.fy = 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180);
  K.cx = 0.5 * width - 0.5;  // centre of the image in the pixel-centre convention
  K.cy = 0.5 * height - 0.5;
  K.near = near;
  K.far = far;
  K.Validate("figure.camera");
  return K;
}

struct FigureRenderer::Impl {
  std::thread::id thread;
  GLuint prog = 0, vao = 0, vbo = 0, ebo = 0, fbo = 0, rb_c = 0, rb_d = 0;
  GLint loc_P = -1, loc_X = -1, loc_col = -1, loc_shade = -1;
  int w = 0, h = 0;
  std::vector<float> verts;
  std::vector<std::uint8_t> rgba;

  Impl() {
    detail::EnsureContext();
    thread = std::this_thread::get_id();
    prog = detail::BuildProgram(detail::kCameraFrameVs, kFs);
    loc_P = glGetUniformLocation(prog, "P");
    loc_X = glGetUniformLocation(prog, "X_CM");
    loc_col = glGetUniformLocation(prog, "colour");
    loc_shade = glGetUniformLocation(prog, "shade");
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
    if (!detail::ContextAlive() || std::this_thread::get_id() != thread) return;
    detail::EnsureContext();
    FreeTargets();
    glDeleteBuffers(1, &vbo);
    glDeleteBuffers(1, &ebo);
    glDeleteVertexArrays(1, &vao);
    glDeleteProgram(prog);
  }
  void FreeTargets() {
    if (fbo) glDeleteFramebuffers(1, &fbo);
    GLuint rbs[2] = {rb_c, rb_d};
    if (rb_c) glDeleteRenderbuffers(2, rbs);
    fbo = rb_c = rb_d = 0;
  }
  void EnsureTargets(int W, int H) {
    if (W == w && H == h && fbo) return;
    GLint max_rb = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
    if (W > max_rb || H > max_rb)
      InvalidArgument("figure.size", std::to_string(W) + "x" + std::to_string(H),
                      "supersampled size must be <= " + std::to_string(max_rb));
    FreeTargets();
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    GLuint rbs[2];
    glGenRenderbuffers(2, rbs);
    rb_c = rbs[0];
    rb_d = rbs[1];
    glBindRenderbuffer(GL_RENDERBUFFER, rb_c);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, W, H);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_c);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_d);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, W, H);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_d);
    SB_CHECK(glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE);
    w = W;
    h = H;
  }
  void Upload(const Points& V) {
    verts.resize(3 * static_cast<std::size_t>(V.cols()));
    for (std::size_t k = 0; k < verts.size(); ++k) verts[k] = static_cast<float>(V.data()[k]);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(float)), verts.data(), GL_STREAM_DRAW);
  }
  void DrawMesh(const FigureMesh& m, const Isometry3& X_CW) {
    if (m.mesh->NumFaces() == 0) return;
    float X[16];
    detail::ToGl(X_CW * m.X_WM, X);
    glUniformMatrix4fv(loc_X, 1, GL_FALSE, X);
    glUniform4fv(loc_col, 1, m.rgba.data());
    glUniform1i(loc_shade, m.wireframe ? 0 : 1);
    glPolygonMode(GL_FRONT_AND_BACK, m.wireframe ? GL_LINE : GL_FILL);
    Upload(m.mesh->V);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.mesh->F.size() * sizeof(int)), m.mesh->F.data(),
                 GL_STREAM_DRAW);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(m.mesh->F.size()), GL_UNSIGNED_INT, nullptr);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  }
};

FigureRenderer::FigureRenderer() : impl_(std::make_unique<Impl>()) {}
FigureRenderer::~FigureRenderer() = default;

void FigureRenderer::Render(const CameraIntrinsics& K, const Isometry3& X_WC, std::span<const FigureMesh> meshes,
                            std::span<const FigureGraph> graphs, const FigureOptions& opt, ColourImage* out) {
  SB_CHECK(out != nullptr);
  K.Validate("figure.camera");
  opt.Validate();
  if (!X_WC.matrix().allFinite()) InvalidArgument("figure.X_WC", "non-finite", "must be a finite pose");
  for (std::size_t i = 0; i < meshes.size(); ++i)
    detail::ValidateMesh(meshes[i].mesh, meshes[i].X_WM, "figure.meshes[" + std::to_string(i) + "]");
  for (std::size_t i = 0; i < graphs.size(); ++i) {
    const auto& g = graphs[i];
    const std::string f = "figure.graphs[" + std::to_string(i) + "]";
    if (!g.nodes_W.allFinite()) InvalidArgument(f + ".nodes_W", "non-finite", "must be finite [m]");
    if (g.edges.size() > 0 && (g.edges.minCoeff() < 0 || g.edges.maxCoeff() >= g.nodes_W.cols()))
      InvalidArgument(f + ".edges", g.edges.maxCoeff(), "indices must be in [0, " + std::to_string(g.nodes_W.cols()) + ")");
  }
  Impl& m = *impl_;
  SB_CHECK_MSG(std::this_thread::get_id() == m.thread, "FigureRenderer used on a thread other than its creator's");
  detail::EnsureContext();
  const int s = opt.supersample, W = K.width * s, H = K.height * s;
  m.EnsureTargets(W, H);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  const GLenum buf = GL_COLOR_ATTACHMENT0;
  glDrawBuffers(1, &buf);
  glViewport(0, 0, W, H);
  glDisable(GL_CULL_FACE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);  // wireframe / edges drawn on top of coplanar faces
  glDepthMask(GL_TRUE);
  glClearColor(opt.background[0], opt.background[1], opt.background[2], 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(m.prog);
  float P[16];
  detail::ProjectionMatrix(K, P, s);
  glUniformMatrix4fv(m.loc_P, 1, GL_FALSE, P);
  glBindVertexArray(m.vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  const Isometry3 X_CW = X_WC.inverse();

  // 1. Opaque meshes.
  glDisable(GL_BLEND);
  for (const auto& fm : meshes)
    if (fm.rgba[3] >= 1.f) m.DrawMesh(fm, X_CW);
  // 2. Graphs (lattice): edges as lines, nodes as squares, in world coordinates.
  float X[16];
  detail::ToGl(X_CW, X);
  glUniformMatrix4fv(m.loc_X, 1, GL_FALSE, X);
  glUniform1i(m.loc_shade, 0);
  glLineWidth(static_cast<float>(s));
  for (const auto& g : graphs) {
    if (g.nodes_W.cols() == 0) continue;
    m.Upload(g.nodes_W);
    if (g.edges.size() > 0) {
      glUniform4fv(m.loc_col, 1, g.edge_rgba.data());
      glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(g.edges.size() * sizeof(int)), g.edges.data(),
                   GL_STREAM_DRAW);
      glDrawElements(GL_LINES, static_cast<GLsizei>(g.edges.size()), GL_UNSIGNED_INT, nullptr);
    }
    if (g.node_size_px > 0) {
      glUniform4fv(m.loc_col, 1, g.node_rgba.data());
      glPointSize(g.node_size_px * s);
      glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(g.nodes_W.cols()));
    }
  }
  // 3. Transparent meshes, blended over everything, not writing depth (order-independent enough
  //    for one or two overlays).
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  for (const auto& fm : meshes)
    if (fm.rgba[3] < 1.f) m.DrawMesh(fm, X_CW);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glBindVertexArray(0);

  m.rgba.resize(static_cast<std::size_t>(W) * H * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, m.rgba.data());  // rows top-first (see ProjectionMatrix)
  glGetError();  // glLineWidth > 1 may be refused by a strict core context: thin lines are fine

  // Box-filter the s×s supersamples down to the output.
  out->width = K.width;
  out->height = K.height;
  out->rgb.resize(static_cast<std::size_t>(K.width) * K.height * 3);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u)
      for (int c = 0; c < 3; ++c) {
        int acc = 0;
        for (int j = 0; j < s; ++j)
          for (int i = 0; i < s; ++i) acc += m.rgba[(static_cast<std::size_t>(v * s + j) * W + (u * s + i)) * 4 + c];
        out->rgb[(static_cast<std::size_t>(v) * K.width + u) * 3 + c] = static_cast<std::uint8_t>((acc + s * s / 2) / (s * s));
      }
}

}  // namespace sb::render
