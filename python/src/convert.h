#pragma once
/// Conversions between the controller interface's C++ types (controller/api) and the plain
/// Python values of the Python API: dicts of NumPy arrays, floats, ints, strings.
///
/// Layouts (NumPy, C order, float64 unless stated):
///   points           N×3 [m], one point per row (the transpose of the 3×N Eigen matrices)
///   poses            4×4 homogeneous matrices X_AB (a G×4×4 stack for the grippers), [m]
///   depth            H×W float32 [m] along the optical axis, 0 = no return (a copy)
///   twists           G×6 rows [vx vy vz wx wy wz], world frame [m/s, rad/s]
///   index sets       int64 arrays (indices into rest_cloud)
/// Every function needs the GIL (the caller holds it).
#include <map>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "softbench/controller/controller.h"

namespace sb::python {

namespace py = pybind11;

/// 3×N → N×3 array (copy).
py::array_t<double> PointsToArray(const Points& p);
/// 4×4 array of X (row-major homogeneous matrix).
py::array_t<double> PoseToArray(const Isometry3& X);
/// G×4×4 array.
py::array_t<double> PosesToArray(const std::vector<Isometry3>& X);
py::array_t<long long> IndicesToArray(const std::vector<int>& idx);

/// {object_kind, rest_cloud, region, camera: {K: {width, height, fx, fy, cx, cy, near, far},
/// X_WC}, num_grippers, gripper_names, dt, allowed (6 bools), threshold, seed}.
py::dict InfoToDict(const ctrl::EpisodeInfo& info);
/// {regrasp, X_WG: [4×4, ...], held: [int array, ...]}.
py::dict GraspToDict(const ctrl::Grasp& grasp);
/// {time, phase_time, phase, cloud M×3, depth H×W float32 (copied), X_WG G×4×4}. `cloud` may be
/// null (an empty 0×3 array); `depth` may be null when width·height = 0.
py::dict ObservationToDict(double time, double phase_time, const std::string& phase, const Points* cloud,
                           int depth_width, int depth_height, const float* depth, const std::vector<Isometry3>& X_WG);

/// A G×6 array-like (nested lists or an array) → G twists. Throws std::invalid_argument with
/// `what` + the problem for a value that is not numeric, not G×6, or not finite.
std::vector<Twist> TwistsFromPython(const py::handle& value, int num_grippers, const std::string& what);

/// Controller options as Python values: a value that parses whole as an integer → int, else
/// as a finite number → float, else the text (str).
py::dict OptionsToDict(const std::map<std::string, std::string>& options);

}  // namespace sb::python
