// `softbench demo sag`: the engine's sag study for every benchmark object. Stiffness values
// are log-spaced over two decades around each object's default, so the table shows the
// monotone (and for the cantilever foam ~1/E) trend the engine tests assert.
#include <chrono>
#include <cmath>
#include <iostream>

#include <fmt/format.h>

#include "softbench/bench/demo_sag.h"
#include "softbench/bench/provenance.h"
#include "softbench/bench/results_io.h"
#include "softbench/sim/sag_study.h"

namespace sb::bench {

int RunDemoSag(const DemoSagOptions& o) {
  using sim::ObjectKind;
  struct Item {
    ObjectKind kind;
    sim::SagFixture fixture;
  };
  // Cantilevers for bodies with real bending; the mass-spring bodies hang between two ends
  // (a cantilevered cloth just hangs straight down, which measures its length, not ks).
  std::vector<Item> items = {{ObjectKind::kRope, sim::SagFixture::kCantilever},
                             {ObjectKind::kFoamBlock, sim::SagFixture::kCantilever},
                             {ObjectKind::kPaper, sim::SagFixture::kCantilever},
                             {ObjectKind::kShoeSole, sim::SagFixture::kCantilever},
                             {ObjectKind::kFoamCylinder, sim::SagFixture::kCantilever},
                             {ObjectKind::kConvolutedFoam, sim::SagFixture::kCantilever},
                             {ObjectKind::kCloth, sim::SagFixture::kTwoEnds},
                             {ObjectKind::kString, sim::SagFixture::kTwoEnds}};
  int values = o.values;
  if (o.quick) {
    items.resize(2);
    values = 3;
  }
  std::string md = "# Sag under gravity vs stiffness (engine sag study)\n\n";
  md += fmt::format("softbench {}, {}\n\n", CollectProvenance().softbench_version, UtcNowIso());
  CsvTable csv({"object", "fixture", "stiffness_name", "stiffness", "sag_m", "status", "settle_steps", "wall_s"});
  bool all_ok = true;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& it : items) {
    const sim::ObjectSpec spec = sim::DefaultSpec(it.kind);
    const double k0 = sim::Stiffness(spec);
    std::vector<double> ks;
    for (int i = 0; i < values; ++i) ks.push_back(k0 * std::pow(10.0, -1.0 + 2.0 * i / (values - 1)));
    sim::SagStudyOptions so;
    so.fixture = it.fixture;
    std::vector<sim::SagRow> rows;
    try {
      rows = sim::RunSagStudy(spec, ks, so);
    } catch (const std::exception& e) {
      std::cerr << fmt::format("{}: sag study failed: {}\n", sim::ToString(it.kind), e.what());
      all_ok = false;
      continue;
    }
    const std::string fixture = it.fixture == sim::SagFixture::kCantilever ? "cantilever" : "two_ends";
    md += fmt::format("## {} ({})\n\n", sim::ToString(it.kind), fixture) + sim::FormatSagTable(spec, rows) + "\n";
    for (const auto& r : rows) {
      csv.NewRow();
      csv.Add(sim::ToString(it.kind));
      csv.Add(fixture);
      csv.Add(sim::StiffnessName(it.kind));
      csv.Add(r.stiffness);
      csv.Add(r.sag);
      csv.Add(sim::ToString(r.status));
      csv.Add(r.settle_steps);
      csv.Add(r.wall_seconds);
      all_ok = all_ok && r.status == sim::SimStatus::kOk;
    }
    std::cerr << fmt::format("demo sag: {} done ({:.1f} s elapsed)\n", sim::ToString(it.kind),
                             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::cout << md;
  WriteFileAtomic(o.out_dir + "/sag.md", md);
  csv.Write(o.out_dir + "/sag.csv");
  std::cerr << "demo sag: wrote " << o.out_dir << "/sag.md and sag.csv\n";
  return all_ok ? 0 : 1;
}

}  // namespace sb::bench
