#pragma once
/// Sag study: how far an object droops under gravity, per stiffness value. Used by the
/// tests (monotone, ∝ 1/E) and by `softbench demo sag`.
/// Measured fixtures: tet bodies as cantilevers; the string and the cloth between two
/// grippers (as cantilevers they just hang, and the stretch knob barely shows). The tet rope
/// as a cantilever settles slowly (≈ 1100 steps at E = 1e7, 120 Hz); prefer kTwoEnds.
#include <string>
#include <vector>

#include "softbench/sim/object.h"
#include "softbench/sim/world.h"

namespace sb::sim {

enum class SagFixture {
  kCantilever,  ///< one gripper holds the nodes with x_O ≤ grip_length; sag of the far end
  kTwoEnds,     ///< two grippers hold both ends; sag of the middle
};

struct SagStudyOptions {
  SagFixture fixture = SagFixture::kCantilever;
  /// Held length at each end along x_O [m]; 0 → the first node layer (shoe sole: 10 % of
  /// its length, since its outline ends in a single node per layer).
  double grip_length = 0.0;
  WorldOptions world;
  SettleOptions settle;
  void Validate(const std::string& prefix = "sag") const;
};

struct SagRow {
  double stiffness = 0.0;    ///< E [Pa] or ks [N/m] (see StiffnessName)
  double sag = 0.0;          ///< rest z − settled z, mean over the measured nodes [m]
  SimStatus status = SimStatus::kOk;
  int settle_steps = 0;
  double wall_seconds = 0.0;  ///< wall time of the settle [s]
  double wall_per_sim_second = 0.0;  ///< wall [s] per simulated [s]
};

/// Builds a fresh world per value, holds the object, settles from rest, measures.
std::vector<SagRow> RunSagStudy(const ObjectSpec& object, const std::vector<double>& stiffness,
                                const SagStudyOptions& options = {});

/// Nodes held by the fixture at one end (end = 0: min x_O, 1: max x_O), and the measured
/// nodes (far end for a cantilever, the middle layer for two ends).
std::vector<int> SagGripNodes(const ObjectSpec& object, const ObjectMesh& mesh, int end, double grip_length);
std::vector<int> SagMeasureNodes(const ObjectSpec& object, const ObjectMesh& mesh, SagFixture fixture);

/// Cost of the defaults: both ends held (SagGripNodes), settled; then wall time per
/// simulated second of dynamic stepping under the command (5 cm/s up + 0.3 rad/s about y at
/// one end, mirrored at the other, 1 s), and per quasi-static command (0.1 s of it, sign
/// alternating, + Settle), averaged over `commands`. Wall time: it depends on machine load.
struct CostReport {
  std::string object;
  int nodes = 0, tets = 0;
  double wall_per_sim_second = 0.0;   ///< [s/s]
  double wall_per_command = 0.0;      ///< [s]
  double steps_per_command = 0.0;
  SimStatus status = SimStatus::kOk;
};
CostReport MeasureCost(const ObjectSpec& object, const WorldOptions& world = {}, int commands = 3);

/// Markdown table of rows, for the CLI.
std::string FormatSagTable(const ObjectSpec& object, const std::vector<SagRow>& rows);

}  // namespace sb::sim
