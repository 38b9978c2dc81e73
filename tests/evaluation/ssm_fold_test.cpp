// SUMO's SSM conflicts folded into the rows whose merge vehicles they belong to (fold_ssm).
#include <gtest/gtest.h>

#include <limits>

#include "evaluation/test_run.hpp"

namespace rampmerge::evaluation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

sumo::SsmConflict conflict(std::string ego, double ttc, double drac, double pet) {
  sumo::SsmConflict c;
  c.ego = std::move(ego);
  c.foe = "e9.9";
  c.min_ttc_s = ttc;
  c.max_drac_mps2 = drac;
  c.pet_s = pet;
  return c;
}

TEST(FoldSsm, EachConflictGoesToItsVehiclesRow) {
  ShardResults s;
  s.rows.resize(3);
  s.merge_vehicles = {{"e0.0"}, {"e1.0", "e1.1", "e2.0"}, {"e3.0"}};
  fold_ssm(s, {conflict("e1.1", 2.5, 1.0, kInf), conflict("e2.0", 0.7, 4.0, 1.5),
               conflict("e0.0", kInf, 3.5, kInf), conflict("e7.7", 0.1, 99.0, 0.1)});
  for (const CellStats& r : s.rows) EXPECT_TRUE(r.ssm);  // measured, conflicts or not
  EXPECT_EQ(s.rows[0].ssm_conflicts, 1);
  EXPECT_EQ(s.rows[0].ssm_min_ttc_s, kInf);
  EXPECT_DOUBLE_EQ(s.rows[0].ssm_max_drac_mps2, 3.5);
  EXPECT_EQ(s.rows[1].ssm_conflicts, 2);
  EXPECT_DOUBLE_EQ(s.rows[1].ssm_min_ttc_s, 0.7);
  EXPECT_DOUBLE_EQ(s.rows[1].ssm_max_drac_mps2, 4.0);
  EXPECT_DOUBLE_EQ(s.rows[1].ssm_min_pet_s, 1.5);
  // a row without conflicts keeps the neutral values; a vehicle of no row is ignored
  EXPECT_EQ(s.rows[2].ssm_conflicts, 0);
  EXPECT_EQ(s.rows[2].ssm_min_ttc_s, kInf);
  EXPECT_EQ(s.rows[2].ssm_max_drac_mps2, 0.0);
}

}  // namespace
}  // namespace rampmerge::evaluation
