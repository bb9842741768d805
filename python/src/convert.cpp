#include "convert.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace sb::python {

py::array_t<double> PointsToArray(const Points& p) {
  py::array_t<double> a({static_cast<py::ssize_t>(p.cols()), py::ssize_t{3}});
  // A 3×N column-major matrix is N rows of (x, y, z) in memory: the N×3 C-order layout.
  if (p.size() > 0) std::memcpy(a.mutable_data(), p.data(), sizeof(double) * static_cast<size_t>(p.size()));
  return a;
}

namespace {
void CopyRowMajor(const Isometry3& X, double* out) {
  const Eigen::Matrix4d& M = X.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[4 * r + c] = M(r, c);
}
}  // namespace

py::array_t<double> PoseToArray(const Isometry3& X) {
  py::array_t<double> a({py::ssize_t{4}, py::ssize_t{4}});
  CopyRowMajor(X, a.mutable_data());
  return a;
}

py::array_t<double> PosesToArray(const std::vector<Isometry3>& X) {
  py::array_t<double> a({static_cast<py::ssize_t>(X.size()), py::ssize_t{4}, py::ssize_t{4}});
  double* out = a.mutable_data();
  for (size_t g = 0; g < X.size(); ++g) CopyRowMajor(X[g], out + 16 * g);
  return a;
}

py::array_t<long long> IndicesToArray(const std::vector<int>& idx) {
  py::array_t<long long> a(static_cast<py::ssize_t>(idx.size()));
  long long* out = a.mutable_data();
  for (size_t i = 0; i < idx.size(); ++i) out[i] = idx[i];
  return a;
}

py::dict InfoToDict(const ctrl::EpisodeInfo& info) {
  py::dict K;
  const CameraIntrinsics& k = info.camera.K;
  K["width"] = k.width, K["height"] = k.height, K["fx"] = k.fx, K["fy"] = k.fy;
  K["cx"] = k.cx, K["cy"] = k.cy, K["near"] = k.near, K["far"] = k.far;
  py::dict camera;
  camera["K"] = K;
  camera["X_WC"] = PoseToArray(info.camera.X_WC);
  py::array_t<bool> allowed(static_cast<py::ssize_t>(info.allowed.size()));
  for (size_t i = 0; i < info.allowed.size(); ++i) allowed.mutable_data()[i] = info.allowed[i];
  py::list names;
  for (const auto& n : info.gripper_names) names.append(n);
  py::dict d;
  d["object_kind"] = info.object_kind;
  d["rest_cloud"] = PointsToArray(info.rest_cloud);
  d["region"] = IndicesToArray(info.region);
  d["camera"] = camera;
  d["num_grippers"] = info.num_grippers;
  d["gripper_names"] = names;
  d["dt"] = info.dt;
  d["allowed"] = allowed;
  d["threshold"] = info.threshold;
  d["seed"] = info.seed;
  return d;
}

py::dict GraspToDict(const ctrl::Grasp& grasp) {
  py::list X, held;
  for (const auto& x : grasp.X_WG) X.append(PoseToArray(x));
  for (const auto& h : grasp.held) held.append(IndicesToArray(h));
  py::dict d;
  d["regrasp"] = grasp.regrasp;
  d["X_WG"] = X;
  d["held"] = held;
  return d;
}

py::dict ObservationToDict(double time, double phase_time, const std::string& phase, const Points* cloud,
                           int depth_width, int depth_height, const float* depth, const std::vector<Isometry3>& X_WG) {
  const bool has_depth = depth != nullptr && depth_width > 0 && depth_height > 0;
  py::array_t<float> z({static_cast<py::ssize_t>(has_depth ? depth_height : 0),
                        static_cast<py::ssize_t>(has_depth ? depth_width : 0)});
  if (has_depth)
    std::memcpy(z.mutable_data(), depth, sizeof(float) * static_cast<size_t>(depth_width) * depth_height);
  py::dict d;
  d["time"] = time;
  d["phase_time"] = phase_time;
  d["phase"] = phase;
  d["cloud"] = cloud ? PointsToArray(*cloud) : PointsToArray(Points(3, 0));
  d["depth"] = z;
  d["X_WG"] = PosesToArray(X_WG);
  return d;
}

std::vector<Twist> TwistsFromPython(const py::handle& value, int num_grippers, const std::string& what) {
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  if (value.is_none()) throw std::invalid_argument(what + " is None, expected a G×6 array");
  Array a = Array::ensure(value);
  if (!a) {
    PyErr_Clear();
    throw std::invalid_argument(what + " is a " + std::string(py::str(py::type::handle_of(value).attr("__name__"))) +
                                ", expected a G×6 array of numbers");
  }
  std::string shape;
  for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? "×" : "") + std::to_string(a.shape(i));
  if (a.ndim() != 2 || a.shape(1) != 6)
    throw std::invalid_argument(what + " has shape " + (shape.empty() ? "()" : shape) + ", expected " +
                                std::to_string(num_grippers) + "×6 (one [vx vy vz wx wy wz] row per gripper)");
  if (a.shape(0) != num_grippers)
    throw std::invalid_argument(what + " holds " + std::to_string(a.shape(0)) + " twists for " +
                                std::to_string(num_grippers) + " grippers");
  std::vector<Twist> out(static_cast<size_t>(num_grippers));
  const double* x = a.data();
  for (int g = 0; g < num_grippers; ++g) {
    for (int j = 0; j < 6; ++j)
      if (!std::isfinite(x[6 * g + j]))
        throw std::invalid_argument(what + ": gripper " + std::to_string(g) + " component " + std::to_string(j) +
                                    " is not finite (" + std::to_string(x[6 * g + j]) + ")");
    out[g].v = Vec3(x[6 * g], x[6 * g + 1], x[6 * g + 2]);
    out[g].w = Vec3(x[6 * g + 3], x[6 * g + 4], x[6 * g + 5]);
  }
  return out;
}

py::dict OptionsToDict(const std::map<std::string, std::string>& options) {
  py::dict d;
  for (const auto& [key, text] : options) {
    const char* s = text.c_str();
    char* end = nullptr;
    errno = 0;
    const long long i = std::strtoll(s, &end, 10);
    if (!text.empty() && *end == '\0' && errno == 0) {
      d[key.c_str()] = i;
      continue;
    }
    errno = 0;
    const double v = std::strtod(s, &end);
    if (!text.empty() && *end == '\0' && errno == 0 && std::isfinite(v)) {
      d[key.c_str()] = v;
      continue;
    }
    d[key.c_str()] = text;
  }
  return d;
}

}  // namespace sb::python
