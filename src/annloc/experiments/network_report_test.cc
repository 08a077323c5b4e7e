#include "annloc/experiments/network_report.h"

#include <string>

#include "annloc/common/random.h"
#include "gtest/gtest.h"

namespace annloc {
namespace {

TEST(NetworkInfoTable, NamesTheLayersAndTheTrainer) {
  Rng rng(1);
  nn::NetworkOptions no;
  no.layers = {2, 4, 1};
  TrainedScanNet t;
  t.network = nn::Network::Create(no, rng);
  t.options.trainer.algorithm = nn::Algorithm::kAdam;
  t.options.trainer.adam_learning_rate = 0.01f;
  t.options.trainer.batch_size = 8;
  const io::ReportTable table = NetworkInfoTable("t", {{"net", &t.network, &t, "y", "x"}}, false);
  ASSERT_EQ(table.header.size(), 2u);
  EXPECT_EQ(table.rows[1][1], "2-4-1");
  bool named = false;
  for (const auto& row : table.rows) {
    if (row[0] == "training algorithm") named = row[1] == "adam (rate 0.01, batches of 8)";
  }
  EXPECT_TRUE(named);
}

}  // namespace
}  // namespace annloc
