#pragma once
// Internal: the per-thread OSMesa context and small GL utilities. Only src/*.cpp include this
// (GL types never reach the public headers).
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/glext.h>

#include <string>
#include <thread>

#include "softbench/common/camera.h"
#include "softbench/common/geometry.h"

namespace sb::render::detail {

/// Makes sure this thread has a current OSMesa core-3.3 context (created on first use, kept for
/// the thread's lifetime). Throws std::runtime_error if it cannot be created.
void EnsureContext();
/// True if this thread's context still exists (false after thread-local destruction, e.g. for a
/// renderer with static storage duration destroyed after main): then GL objects are not deleted.
bool ContextAlive();

/// Vertex shader shared by the depth and figure renderers: transforms model-frame vertices by
/// X_CM and the projection P, and passes the camera-frame position p_C on. Its z interpolates
/// perspective-correctly and is affine in 3D, so a fragment writing p_C.z gets the exact
/// eye-space Z of the surface at the pixel centre (up to float).
inline constexpr const char* kCameraFrameVs = R"(#version 330 core
layout(location = 0) in vec3 p_M;
uniform mat4 P;
uniform mat4 X_CM;
out vec3 p_C;
void main() {
  vec4 q = X_CM * vec4(p_M, 1.0);
  p_C = q.xyz;
  gl_Position = P * q;
})";

/// Compiles and links a program; throws std::runtime_error with the info log on failure.
GLuint BuildProgram(const char* vs, const char* fs);

/// Column-major GL projection mapping OpenCV-frame camera points to clip space, including the
/// +0.5 pixel-centre offset. GL window coords of pixel centre (u, v) are (u + 0.5, v + 0.5), i.e.
/// GL row j holds image row j and glReadPixels gives rows top-first. Winding is mirrored, so
/// culling must stay off.
/// `scale` renders the same view at s× resolution (figures).
void ProjectionMatrix(const CameraIntrinsics& K, float out[16], int scale = 1);
/// Column-major float copy of X (4×4).
void ToGl(const Isometry3& X, float out[16]);

/// Throws std::invalid_argument if the mesh is null, a face index is outside [0, nv), or a
/// vertex/pose is not finite. `field` names the scene entry, e.g. "scene[2]".
void ValidateMesh(const TriangleMesh* mesh, const Isometry3& X_WM, const std::string& field);

}  // namespace sb::render::detail
