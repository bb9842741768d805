#include "gl_context.h"

#include <malloc.h>

#include <cmath>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "softbench/common/check.h"

namespace sb::render::detail {
namespace {

// Owns one context for one thread; destroyed at thread exit.
// `alive` is a separate, trivially destructible thread_local, so renderers with static storage
// duration (destroyed after the thread-locals of the main thread) can still ask safely.
thread_local OSMesaContext alive = nullptr;
struct ThreadContext {
  OSMesaContext ctx = nullptr;
  unsigned char buf[2 * 2 * 4] = {};  // 2×2 default framebuffer: all rendering goes to FBOs
  std::thread::id owner;
  ~ThreadContext() {
    alive = nullptr;
    if (ctx) OSMesaDestroyContext(ctx);
  }
};
thread_local ThreadContext tls;

void TuneMallocOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Why: llvmpipe frees/reallocates large scene buffers every frame; under glibc's dynamic mmap
    // threshold each becomes mmap/munmap + page faults: draws 2.5× slower (engine/render/README.md).
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
  });
}

}  // namespace

void EnsureContext() {
  if (tls.ctx) {
    if (OSMesaGetCurrentContext() != tls.ctx) OSMesaMakeCurrent(tls.ctx, tls.buf, GL_UNSIGNED_BYTE, 2, 2);
    return;
  }
  TuneMallocOnce();
  const int attribs[] = {OSMESA_FORMAT,         OSMESA_RGBA,         OSMESA_DEPTH_BITS,
                         24,                    OSMESA_STENCIL_BITS, 0,
                         OSMESA_ACCUM_BITS,     0,                   OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,   OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 3,            0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx) throw std::runtime_error("OSMesaCreateContextAttribs(core 3.3) failed: is libosmesa6 (llvmpipe) installed?");
  if (!OSMesaMakeCurrent(ctx, tls.buf, GL_UNSIGNED_BYTE, 2, 2)) {
    OSMesaDestroyContext(ctx);
    throw std::runtime_error("OSMesaMakeCurrent failed");
  }
  tls.ctx = ctx;
  tls.owner = std::this_thread::get_id();
  alive = ctx;
}

bool ContextAlive() { return alive != nullptr; }

static GLuint Compile(GLenum type, const char* src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw std::runtime_error(std::string("GLSL compile error: ") + log);
  }
  return s;
}

GLuint BuildProgram(const char* vs, const char* fs) {
  GLuint v = Compile(GL_VERTEX_SHADER, vs), f = Compile(GL_FRAGMENT_SHADER, fs);
  GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    glDeleteProgram(p);
    throw std::runtime_error(std::string("GLSL link error: ") + log);
  }
  return p;
}

void ProjectionMatrix(const CameraIntrinsics& K, float out[16], int scale) {
  // Pixel (u, v) in OpenCV convention is mapped to GL window coords (u + 0.5, v + 0.5): the image
  // is rendered upside down in GL terms, so glReadPixels returns rows top-first (no flip pass).
  // Without the +0.5 a tilted plane with an off-centre principal point is 11 mm off (engine/render/README.md).
  const double s = scale, W = K.width * s, H = K.height * s;
  const double fx = K.fx * s, fy = K.fy * s;
  const double cx = s * (K.cx + 0.5), cy = s * (K.cy + 0.5);  // upscaled image: c' + 0.5 = s·(c + 0.5)
  const double n = K.near, f = K.far;
  double M[4][4] = {};
  M[0][0] = 2 * fx / W;
  M[0][2] = 2 * cx / W - 1;
  M[1][1] = 2 * fy / H;
  M[1][2] = 2 * cy / H - 1;
  M[2][2] = (f + n) / (f - n);
  M[2][3] = -2 * f * n / (f - n);
  M[3][2] = 1;  // w_clip = +Z: the camera looks down +z
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[c * 4 + r] = static_cast<float>(M[r][c]);
}

void ToGl(const Isometry3& X, float out[16]) {
  const Eigen::Matrix4d M = X.matrix();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[c * 4 + r] = static_cast<float>(M(r, c));
}

void ValidateMesh(const TriangleMesh* mesh, const Isometry3& X_WM, const std::string& field) {
  if (!mesh) InvalidArgument(field + ".mesh", "null", "must point to a TriangleMesh");
  if (!X_WM.matrix().allFinite()) InvalidArgument(field + ".X_WM", "non-finite", "must be a finite pose");
  if (!mesh->V.allFinite()) InvalidArgument(field + ".mesh.V", "non-finite", "vertices must be finite [m]");
  const int nv = mesh->NumVertices();
  if (mesh->F.size() > 0 && (mesh->F.minCoeff() < 0 || mesh->F.maxCoeff() >= nv)) {
    std::string v = "[" + std::to_string(mesh->F.minCoeff()) + ", " + std::to_string(mesh->F.maxCoeff()) + "]";
    InvalidArgument(field + ".mesh.F", v, "face indices must be in [0, " + std::to_string(nv) + ")");
  }
}

}  // namespace sb::render::detail
