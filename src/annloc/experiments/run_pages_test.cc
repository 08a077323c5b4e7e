#include "annloc/experiments/run_pages.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/localization/factory.h"
#include "annloc/sim/test_worlds.h"

namespace annloc {
namespace {

// 23 records along a straight line in the arena, 0.1 m apart, with a
// constant scan and the truth equal to the odometry.
std::vector<LocalizeRecord> LineRecords(const WorldSpec& spec) {
  std::vector<double> t;
  std::vector<Pose2D> odo;
  std::vector<std::vector<float>> ranges;
  for (int i = 0; i < 23; ++i) {
    t.push_back(0.1 * i);
    odo.push_back({1.0 + 0.1 * i, 1.0, 0.0});
    ranges.emplace_back(spec.laser.beams, 1.5f);
  }
  return MakeRecords(t, odo, ranges, odo, spec.laser, "test");
}

TEST(MethodsViewTest, KeepsEveryStrideAndTheLastRecordForEachMethod) {
  const WorldSpec spec = sim_testing::MakeArena();
  const std::vector<LocalizeRecord> recs = LineRecords(spec);
  io::RunViewOptions vo;
  vo.max_frames = 5;  // 23 records: stride 6, frames 0 6 12 18 22
  MethodsView view(recs, {"dr", "mcl"}, vo);
  EXPECT_EQ(view.kept(), (std::vector<size_t>{0, 6, 12, 18, 22}));

  std::unique_ptr<Localizer> dr =
      MakeMethod("dr", spec.world.grid, spec.laser, {}, 1, nullptr, nullptr);
  std::unique_ptr<Localizer> mcl =
      MakeMethod("mcl", spec.world.grid, spec.laser, {}, 2, nullptr, nullptr);
  dr->Reset(*recs[0].truth, Eigen::Matrix3d::Identity() * 1e-4);
  mcl->Reset(*recs[0].truth, Eigen::Matrix3d::Identity() * 1e-2);
  // The two methods on two threads at once, as compare runs them.
  LocalizeTrace t_dr, t_mcl;
  std::thread other([&] { t_mcl = RunLocalizer(*mcl, recs, view.Observer(1)); });
  t_dr = RunLocalizer(*dr, recs, view.Observer(0));
  other.join();

  const auto dir = std::filesystem::temp_directory_path() / "annloc_methods_view_test";
  std::filesystem::remove_all(dir);
  EXPECT_EQ(view.Write(dir, "arena_view", "two methods", spec.world, spec.laser),
            dir / "arena_view.html");
  EXPECT_TRUE(std::filesystem::exists(dir / "arena_view_map.png"));
  std::ifstream in(dir / "arena_view_frames.jsonl");
  std::string line;
  std::getline(in, line);
  const nlohmann::json header = nlohmann::json::parse(line);
  EXPECT_EQ(header["agents"][0]["methods"], (nlohmann::json{"dr", "mcl"}));
  size_t k = 0;
  for (; std::getline(in, line); ++k) {
    ASSERT_LT(k, view.kept().size());
    const size_t i = view.kept()[k];
    const nlohmann::json f = nlohmann::json::parse(line);
    EXPECT_EQ(f["i"], i);
    const nlohmann::json& a = f["agents"][0];
    EXPECT_EQ(a["scan"].size(), static_cast<size_t>(spec.laser.beams));
    ASSERT_EQ(a["est"].size(), 2u);
    EXPECT_NEAR(a["est"][0]["pose"][0].get<double>(), t_dr.estimates[i].pose.x, 1e-3);
    EXPECT_NEAR(a["est"][1]["pose"][0].get<double>(), t_mcl.estimates[i].pose.x, 1e-3);
    EXPECT_FALSE(a["est"][0].contains("particles"));  // dead reckoning has none
    EXPECT_TRUE(a["est"][1].contains("particles"));
    // Odometry equals the truth here, so the anchored odometry is the truth.
    EXPECT_NEAR(a["odom"][0].get<double>(), recs[i].truth->x, 1e-3);
  }
  EXPECT_EQ(k, view.kept().size());
  std::filesystem::remove_all(dir);
}

TEST(MethodsViewTest, RefusesNoMethodsAndUnknownIndices) {
  const WorldSpec spec = sim_testing::MakeArena();
  const std::vector<LocalizeRecord> recs = LineRecords(spec);
  EXPECT_THROW(MethodsView(recs, {}), InputError);
  MethodsView view(recs, {"dr"});
  EXPECT_THROW(view.Observer(1), std::out_of_range);
}

}  // namespace
}  // namespace annloc
