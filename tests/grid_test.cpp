#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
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

// The slabs of a distributed solve: every node of the first two axes owned by exactly one rank,
// the ranks a P_0 x P_1 grid in row-major order, P_0 x P_1 the feasible factorisation whose
// largest rank stores the fewest nodes (found here by building every one), the ranges of a cut
// axis within one node of each other, the stored ranges the owned ones and the g nodes beyond.
TEST(Slab, RanksOwnEveryNodeOnceAndStoreTheirGhosts) {
  for (int planes : {1, 2, 4, 7, 13})
    for (int rows : {1, 3, 5})
      for (int ranks = 1; ranks <= 6; ++ranks)
        for (int ghost : {0, 2, 3}) {
          const SlabShape shape{planes, rows, 10, ghost};
          // The largest rank's stored points of each feasible split, built rank by rank.
          std::int64_t fewest = -1;
          int best_p0 = 0;
          for (int p0 = 1; p0 <= ranks; ++p0) {
            if (ranks % p0 != 0 || p0 > planes || ranks / p0 > rows) continue;
            const int p1 = ranks / p0;
            std::int64_t most = 0;
            for (int r = 0; r < ranks; ++r) {
              const std::array<int, 2> n{planes, rows}, part{r / p1, r % p1}, p{p0, p1};
              std::int64_t stored = 10;
              for (int a = 0; a < 2; ++a) {
                const int b = n[a] / p[a] * part[a] + std::min(part[a], n[a] % p[a]);
                const int e = b + n[a] / p[a] + (part[a] < n[a] % p[a] ? 1 : 0);
                stored *= std::min(n[a], e + ghost) - std::max(0, b - ghost);
              }
              most = std::max(most, stored);
            }
            if (fewest < 0 || most <= fewest) fewest = most, best_p0 = p0;
          }
          if (best_p0 == 0) {
            EXPECT_THROW(slab_of(shape, ranks, 0), std::invalid_argument);
            continue;
          }
          std::vector<int> owner(std::size_t(planes * rows), -1);
          std::int64_t most = 0;
          for (int r = 0; r < ranks; ++r) {
            const Slab s = slab_of(shape, ranks, r);
            ASSERT_EQ(s.split[0], best_p0) << planes << " x " << rows << " on " << ranks;
            ASSERT_EQ(s.split[1], ranks / best_p0);
            most = std::max(most, s.stored_size());
            const std::array<int, 2> n{planes, rows};
            for (int a = 0; a < 2; ++a) {
              const int parts = s.split[a];
              EXPECT_TRUE(s.owned(a) == n[a] / parts || s.owned(a) == n[a] / parts + 1);
              EXPECT_EQ(s.stored_begin[a], std::max(0, s.begin[a] - ghost));
              EXPECT_EQ(s.stored_end[a], std::min(n[a], s.end[a] + ghost));
            }
            for (int i = s.begin[0]; i < s.end[0]; ++i)
              for (int j = s.begin[1]; j < s.end[1]; ++j) {
                EXPECT_EQ(owner[std::size_t(i * rows + j)], -1) << "node " << i << ", " << j;
                owner[std::size_t(i * rows + j)] = r;
              }
            // Row-major over the stored box, runs of owned rows one per owned plane.
            EXPECT_EQ(s.stored_size(), std::int64_t(s.stored(0)) * s.stored(1) * 10);
            EXPECT_EQ(s.owned_size(), s.owned(0) * s.owned_run_size());
            EXPECT_EQ(s.local(s.stored_begin[0], s.stored_begin[1]), 0);
            EXPECT_EQ(s.local(s.stored_end[0] - 1, s.stored_end[1] - 1), s.stored_size() - 10);
            if (s.owned(0) > 1) {
              EXPECT_EQ(s.owned_run(1) - s.owned_run(0), s.plane_stride());
            }
          }
          EXPECT_EQ(most, fewest);
          // Rank r_0 P_1 + r_1 owns range r_0 of axis 0 and r_1 of axis 1, in order.
          const int p1 = ranks / best_p0;
          for (int i = 0; i < planes; ++i)
            for (int j = 0; j < rows; ++j) {
              const int r = owner[std::size_t(i * rows + j)];
              ASSERT_GE(r, 0) << "node " << i << ", " << j << " owned by no rank";
              if (i > 0) {
                EXPECT_GE(r / p1, owner[std::size_t((i - 1) * rows + j)] / p1);
              }
              if (j > 0) {
                EXPECT_GE(r, owner[std::size_t(i * rows + j - 1)]);
              }
            }
        }
}

// The full lane change's y_E x y_C (15 x 23 nodes, ENO2's 2 ghosts): 4 ranks store 10 x 14 nodes
// each as 2 x 2 (8 x 23 as 4 slabs of planes), 8 ranks 10 x 10 as 2 x 4; equal splits go to the
// larger P_0; a periodic axis is never cut; K planes of one row on K ranks (the instruments'
// gather) stay K slabs.
TEST(Slab, TheSplitStoresTheFewestNodesOnItsLargestRank) {
  const SlabShape lane{15, 23, 10, 2};
  EXPECT_EQ(slab_of(lane, 4, 0).split, (std::array<int, 2>{2, 2}));
  EXPECT_EQ(slab_of(lane, 8, 0).split, (std::array<int, 2>{2, 4}));
  EXPECT_EQ(slab_of(SlabShape{4, 4, 10, 0}, 2, 0).split, (std::array<int, 2>{2, 1}));
  EXPECT_EQ(slab_of(SlabShape{7, 5, 10, 0, {true, false}}, 5, 0).split, (std::array<int, 2>{1, 5}));
  EXPECT_EQ(slab_of(SlabShape{7, 5, 10, 0, {false, true}}, 5, 0).split, (std::array<int, 2>{5, 1}));
  EXPECT_EQ(slab_of(SlabShape{9, 1, 100, 0}, 9, 3).split, (std::array<int, 2>{9, 1}));
}

TEST(Slab, RanksTheFirstTwoAxesCannotHoldAreRefusedWithTheCountsThatFit) {
  try {
    slab_of(SlabShape{2, 3, 10, 2}, 7, 0);
    FAIL() << "7 ranks on 2 x 3 nodes accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("first two axes have 2 x 3 nodes; 7 ranks"), std::string::npos) << what;
    EXPECT_NE(what.find("one of 1, 2, 3, 4, 6 ranks"), std::string::npos) << what;
  }
  EXPECT_THROW(slab_of(SlabShape{7, 1, 10, 2}, 8, 0), std::invalid_argument);
  try {
    slab_of(SlabShape{7, 5, 10, 2, {true, false}}, 6, 0);
    FAIL() << "a periodic first axis cut";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("7 (periodic: never cut) x 5 nodes"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(slab_of(SlabShape{7, 1, 10, 2}, 2, 2), std::invalid_argument);
  EXPECT_THROW(slab_of(SlabShape{7, 1, 0, 2}, 2, 0), std::invalid_argument);
  EXPECT_THROW(slab_of(SlabShape{7, 0, 10, 2}, 2, 0), std::invalid_argument);
}

}  // namespace
}  // namespace hjzones
