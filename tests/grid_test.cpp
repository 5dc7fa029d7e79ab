#include <gtest/gtest.h>

#include "hjzones/grid.hpp"

namespace hjzones {
namespace {

TEST(Grid, RowMajorIndexFormulaAndInverse) {
  const Grid<3> g(std::array<Axis, 3>{Axis{"a", "", 0, 1, 3, false}, Axis{"b", "", 0, 1, 4, true},
                                      Axis{"c", "", 0, 1, 5, false}});
  EXPECT_EQ(g.size(), 60);
  EXPECT_EQ(g.stride(2), 1);
  EXPECT_EQ(g.stride(1), 5);
  EXPECT_EQ(g.stride(0), 20);
  EXPECT_EQ(g.flat_index({2, 1, 3}), 2 * 20 + 1 * 5 + 3);
  for (std::int64_t f = 0; f < g.size(); ++f) EXPECT_EQ(g.flat_index(g.multi_index(f)), f);
}

TEST(Grid, PeriodicAxisHasNoDuplicatedEndPoint) {
  const Axis open{"x", "m", -1, 1, 5, false}, angle{"psi", "rad", 0, 8, 4, true};
  EXPECT_DOUBLE_EQ(open.spacing(), 0.5);
  EXPECT_DOUBLE_EQ(open.coordinate(4), 1.0);  // both ends are nodes
  EXPECT_DOUBLE_EQ(angle.spacing(), 2.0);
  EXPECT_DOUBLE_EQ(angle.coordinate(3), 6.0);  // the last node is one spacing before the end
}

TEST(Grid, InvalidAxesAreRejectedWithTheAxisName) {
  try {
    Grid<1>(std::array<Axis, 1>{Axis{"v_E", "m/s", 2, 1, 10, false}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("v_E"), std::string::npos);
  }
  EXPECT_THROW(Grid<1>(std::array<Axis, 1>{Axis{"x", "", 0, 1, 2, false}}), std::invalid_argument);
  EXPECT_THROW(Grid<2>(std::vector<Axis>{Axis{"x", "", 0, 1, 5, false}}), std::invalid_argument);
}

}  // namespace
}  // namespace hjzones
