#include "pipeline/cli_options.h"

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include "pipeline/detect_command.h"
#include "vision/leg_detector.h"

namespace sgcal {
namespace {

// Each row of kDetectorFlags against the detector's own Validate(): an out-of-range value of the field the
// flag sets is reported under that flag, and the flag is one that `sgcal detect` has.
TEST(CliOptionsTest, EveryDetectorFlagLeadsTheMessageOfTheFieldItSets) {
  struct Case {
    std::string flag;
    std::function<void(DetectorOptions&)> set_bad_value;
  };
  const std::vector<Case> cases = {
      {"--edge-candidates", [](DetectorOptions& o) { o.edge_candidates = 0; }},
      {"--model-error-scale", [](DetectorOptions& o) { o.model_error_scale = -1.0; }},
      {"--pair-width-px", [](DetectorOptions& o) { o.pair_width_px = 0.01; }},
      {"--reach-error-scale", [](DetectorOptions& o) { o.reach_error_scale = -1.0; }},
      {"--inside-reach-px", [](DetectorOptions& o) { o.step.inside_half_width_px = 0.5; }},
      {"--profile-consistency", [](DetectorOptions& o) { o.step.profile_consistency_sd = -1.0; }},
  };
  ASSERT_EQ(cases.size(), kDetectorFlags.size());
  CLI::App app;
  AddDetectCommand(app);
  const CLI::App* detect = app.get_subcommand("detect");
  for (const Case& c : cases) {
    SCOPED_TRACE(c.flag);
    DetectorOptions o;
    ASSERT_EQ(o.Validate(), "");
    c.set_bad_value(o);
    const std::string e = o.Validate();
    ASSERT_NE(e, "");
    EXPECT_EQ(NameDetectorFlag(e), c.flag + ": " + e);
    EXPECT_EQ(NameDetectorFlag("run: detector: " + e), c.flag + ": run: detector: " + e);
    EXPECT_NO_THROW(detect->get_option(c.flag));
  }
}

TEST(CliOptionsTest, AMessageWithoutAFlaggedFieldIsUnchanged) {
  DetectorOptions o;
  o.band_px = 0.0;  // no flag sets it
  const std::string e = o.Validate();
  ASSERT_TRUE(e.starts_with("band_px:")) << e;
  EXPECT_EQ(NameDetectorFlag("detector: " + e), "detector: " + e);
  // Only whole field names followed by ':' count.
  EXPECT_EQ(NameDetectorFlag("step.pair_width_px: x"), "step.pair_width_px: x");
  EXPECT_EQ(NameDetectorFlag("outer_pair_width_px: x"), "outer_pair_width_px: x");
  EXPECT_EQ(NameDetectorFlag("pair_width_px x"), "pair_width_px x");
  EXPECT_EQ(NameDetectorFlag(""), "");
  // The first field named wins.
  EXPECT_EQ(NameDetectorFlag("edge_candidates: y, pair_width_px: x"), "--edge-candidates: edge_candidates: y, pair_width_px: x");
  EXPECT_EQ(NameDetectorFlag("a: pair_width_px: y, edge_candidates: x"), "--pair-width-px: a: pair_width_px: y, edge_candidates: x");
}

}  // namespace
}  // namespace sgcal
