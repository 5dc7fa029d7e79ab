#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "hjzones/cell_minimum.hpp"
#include "hjzones/grid.hpp"
#include "hjzones/slab.hpp"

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

namespace hjzones {
namespace {

// The cell minimum against a search by coordinates: every fine node within half a coarse
// spacing of the coarse node on each axis (periodic distance on the periodic axis).
TEST(Grid, CellMinimumIsTheMinimumOverEachCoarseCellByCoordinates) {
  for (int r : {1, 2, 3, 4}) {
    const std::vector<Axis> coarse_axes{Axis{"a", "", -1, 2, 4, false},
                                        Axis{"psi", "rad", 0, 6.283185307179586, 5, true}};
    const std::vector<Axis> fine_axes = refined_axes(coarse_axes, r);
    const Grid<2> coarse(std::array<Axis, 2>{coarse_axes[0], coarse_axes[1]});
    const Grid<2> fine(std::array<Axis, 2>{fine_axes[0], fine_axes[1]});
    ASSERT_EQ(fine.points(0), 3 * r + 1);
    ASSERT_EQ(fine.points(1), 5 * r);
    std::vector<float> v(fine.size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = float(std::sin(1.7 * double(i)) + 0.01 * i);
    std::vector<float> out(coarse.size());
    cell_minimum(coarse, fine, r, v, out);
    for (std::int64_t c = 0; c < coarse.size(); ++c) {
      const auto ci = coarse.multi_index(c);
      float m = std::numeric_limits<float>::infinity();
      for (std::int64_t f = 0; f < fine.size(); ++f) {
        const auto fi = fine.multi_index(f);
        bool in = true;
        for (int k = 0; k < 2; ++k) {
          double d = std::abs(fine.coordinate(k, fi[k]) - coarse.coordinate(k, ci[k]));
          if (coarse.axis(k).periodic) d = std::min(d, 2 * 3.141592653589793 - d);
          in = in && d <= coarse.spacing(k) / 2 + 1e-9;
        }
        if (in) m = std::min(m, v[f]);
      }
      EXPECT_EQ(out[c], m) << "r " << r << " node " << c;
    }
  }
}

// The slabs of a distributed solve: every plane owned by exactly one rank, in rank order, the
// sizes within one plane of each other, the stored planes the owned ones and the g beyond them.
TEST(Slab, RanksOwnEveryPlaneOnceAndStoreTheirGhostPlanes) {
  for (int planes : {1, 4, 7, 13})
    for (int ranks = 1; ranks <= planes && ranks <= 5; ++ranks)
      for (int ghost : {0, 2, 3}) {
        int next = 0;
        for (int r = 0; r < ranks; ++r) {
          const Slab s = slab_of(planes, 10, ranks, r, ghost);
          EXPECT_EQ(s.begin, next);
          EXPECT_TRUE(s.owned_planes() == planes / ranks || s.owned_planes() == planes / ranks + 1);
          EXPECT_EQ(s.stored_begin, std::max(0, s.begin - ghost));
          EXPECT_EQ(s.stored_end, std::min(planes, s.end + ghost));
          EXPECT_EQ(s.origin() + s.owned_offset(), s.begin * 10);
          EXPECT_EQ(s.stored_size(), (s.stored_end - s.stored_begin) * 10);
          next = s.end;
        }
        EXPECT_EQ(next, planes);
      }
}

TEST(Slab, MoreRanksThanPlanesIsRefusedWithTheLargestCount) {
  try {
    slab_of(7, 10, 8, 0, 2);
    FAIL() << "8 ranks on 7 planes accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("has 7 nodes, fewer than the 8 ranks"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("at most 7 ranks"), std::string::npos) << e.what();
  }
  EXPECT_THROW(slab_of(7, 10, 2, 2, 2), std::invalid_argument);
  EXPECT_THROW(slab_of(7, 0, 2, 0, 2), std::invalid_argument);
}

}  // namespace
}  // namespace hjzones
