// sgcal run --expect: which figures count as worse than a baseline report.
#include "pipeline/baseline.h"

#include <gtest/gtest.h>

#include "scenes/errors.h"

namespace sgcal {
namespace {

TEST(RunExpectTest, FlagsOnlyFiguresWorseThanTheBaselineBeyondTolerance) {
  nlohmann::json base = {{"format", "sgcal-report"},
                         {"accuracy", {{"position_error_after_m", 1e-4}, {"orientation_error_after_rad", 1e-3}}},
                         {"detection", {{"legs_ok", 100}}},
                         {"parameters", {{"x_A2", {{"abs_error_m", 5e-5}}}}}};
  nlohmann::json same = base;
  EXPECT_TRUE(CompareWithBaseline(same, base, "b.json", ExpectOptions{}).empty());
  nlohmann::json slightly = base;
  slightly["accuracy"]["position_error_after_m"] = 1.05e-4;  // within 10 %
  EXPECT_TRUE(CompareWithBaseline(slightly, base, "b.json", ExpectOptions{}).empty());
  nlohmann::json worse = base;
  worse["accuracy"]["position_error_after_m"] = 1.5e-4;
  worse["parameters"]["x_A2"]["abs_error_m"] = 1e-4;
  worse["detection"]["legs_ok"] = 99;
  const auto w = CompareWithBaseline(worse, base, "b.json", ExpectOptions{});
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NE(w[0].find("accuracy.position_error_after_m"), std::string::npos);
  nlohmann::json bad = base;
  bad["accuracy"]["position_error_after_m"] = "small";
  EXPECT_THROW(CompareWithBaseline(base, bad, "b.json", ExpectOptions{}), InputError);
}

}  // namespace
}  // namespace sgcal
