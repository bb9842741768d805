// Option tables: defaults round-trip, range and word checks, error messages.
#include <catch2/catch.hpp>

#include "softbench/baselines/adaptive.h"
#include "softbench/baselines/pose_replay.h"

using namespace sb::ctrl;

namespace {

std::map<std::string, std::string> DefaultsOf(const std::vector<OptionInfo>& infos) {
  std::map<std::string, std::string> kv;
  for (const auto& i : infos) kv[i.key] = i.default_value;
  return kv;
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

TEST_CASE("options: listed defaults parse back to the struct defaults", "[baselines][options]") {
  CHECK(ParsePoseReplayOptions(DefaultsOf(PoseReplayOptionInfo())) == PoseReplayOptions{});
  CHECK(ParseAdaptiveOptions(DefaultsOf(AdaptiveOptionInfo())) == AdaptiveOptions{});
  CHECK(PoseReplayOptionInfo().size() == 6);
  // Negative control for the comparison: one changed key is seen.
  CHECK_FALSE(ParseAdaptiveOptions({{"min_step", "0.5"}}) == AdaptiveOptions{});
  // Every listed default lies in its own range; words have lo > hi.
  for (const auto& infos : {PoseReplayOptionInfo(), AdaptiveOptionInfo()})
    for (const auto& i : infos) {
      CAPTURE(i.key);
      CHECK_FALSE(i.help.empty());
      if (i.lo <= i.hi) {
        const double v = std::stod(i.default_value);
        CHECK(v >= i.lo);
        CHECK(v <= i.hi);
      }
    }
  // The spelled-out keys the bench documents.
  const auto kv = DefaultsOf(AdaptiveOptionInfo());
  for (const char* k : {"gain", "ramp", "damping", "broyden_rate", "features", "max_linear_speed", "max_angular_speed",
                        "rigidity", "init"})
    CHECK(kv.count(k) == 1);
  CHECK(DefaultsOf(PoseReplayOptionInfo()).at("pos_tol") == "1e-04");  // YAML reads it as a float
}

TEST_CASE("options: given values override, bad ones throw naming key, value and expectation", "[baselines][options]") {
  const PoseReplayOptions p = ParsePoseReplayOptions({{"gain", "2.5"}, {"pos_tol", "1e-3"}});
  CHECK(p.gain == 2.5);
  CHECK(p.pos_tol == 1e-3);
  CHECK(p.ramp == PoseReplayOptions{}.ramp);

  CHECK(MessageOf([] {
          ParsePoseReplayOptions({{"gain", "-1"}});
        }) == "controller.options.gain = -1: must be a number in [1e-06, 100]");
  CHECK(MessageOf([] {
          ParsePoseReplayOptions({{"gain", "fast"}});
        }).rfind("controller.options.gain = fast: ", 0) == 0);
  CHECK(MessageOf([] {
          ParsePoseReplayOptions({{"gian", "1"}});
        }).rfind("controller.options.gian = 1: unknown option", 0) == 0);
  CHECK(MessageOf([] {
          ParseAdaptiveOptions({{"features", "2.5"}});
        }).rfind("controller.options.features = 2.5: must be a whole number", 0) == 0);
  CHECK(MessageOf([] {
          ParseAdaptiveOptions({{"init", "random"}});
        }) == "controller.options.init = random: must be one of rigidity | explore");
  CHECK(MessageOf([] {
          ParseAdaptiveOptions({{"broyden_rate", "1.5"}});
        }) == "controller.options.broyden_rate = 1.5: must be a number in [0, 1]");
  CHECK(ParseAdaptiveOptions({{"init", "explore"}, {"features", "12"}}).features == 12);

  // Structs built in code get the same checks.
  PoseReplayOptions bad;
  bad.max_linear_speed = 0;
  CHECK_THROWS_AS(PoseReplayController(bad), std::invalid_argument);
  AdaptiveOptions abad;
  abad.init = "guess";
  CHECK_THROWS_AS(AdaptiveController(abad), std::invalid_argument);
  abad = {};
  abad.features = 0;
  CHECK_THROWS_AS(AdaptiveController(abad), std::invalid_argument);
}
