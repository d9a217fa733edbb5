#include "estimator/view_selection.h"

#include <gtest/gtest.h>

#include <numeric>
#include <set>

namespace occ {
namespace {

std::vector<int> Ids(int n, int first = 0) {
  std::vector<int> v(n);
  std::iota(v.begin(), v.end(), first);
  return v;
}

TEST(ViewSelection, AllByDefault) {
  ViewSelection s;
  EXPECT_TRUE(s.all());
  EXPECT_EQ(SelectViews(Ids(7), s, 0), Ids(7));
}

TEST(ViewSelection, RatiosKeepEveryKthView) {
  ViewSelection half;
  half.view_ratio = 0.5;
  std::vector<int> evens;
  for (int i = 0; i < 60; i += 2) evens.push_back(i);
  EXPECT_EQ(SelectViews(Ids(60), half, 0), evens);
  ViewSelection quarter;
  quarter.view_ratio = 0.25;
  std::vector<int> fourths;
  for (int i = 0; i < 60; i += 4) fourths.push_back(i + 100);
  EXPECT_EQ(SelectViews(Ids(60, 100), quarter, 0), fourths);
}

TEST(ViewSelection, KViewsSpreadEvenly) {
  ViewSelection s;
  s.views = 7;
  // floor(j * 10 / 7) for j = 0..6.
  EXPECT_EQ(SelectViews(Ids(10), s, 0), (std::vector<int>{0, 1, 2, 4, 5, 7, 8}));
  s.views = 50;  // more than there are
  EXPECT_EQ(SelectViews(Ids(10), s, 0), Ids(10));
  ViewSelection tiny;
  tiny.view_ratio = 0.01;
  EXPECT_EQ(SelectViews(Ids(10), tiny, 0).size(), 1u);
}

TEST(ViewSelection, SeededSubsetsAreReproducible) {
  ViewSelection s;
  s.views = 12;
  s.view_seed = 42;
  const std::vector<int> a = SelectViews(Ids(60), s, 3);
  EXPECT_EQ(a, SelectViews(Ids(60), s, 3));
  ASSERT_EQ(a.size(), 12u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::set<int>(a.begin(), a.end()).size(), 12u);
  EXPECT_NE(a, SelectViews(Ids(60), s, 4));  // another scene
  s.view_seed = 43;
  EXPECT_NE(a, SelectViews(Ids(60), s, 3));
}

TEST(ViewSelection, Problems) {
  ViewSelection s;
  s.views = 3;
  s.view_ratio = 0.5;
  EXPECT_FALSE(s.Problem().empty());
  s.views = 0;
  s.view_ratio = 1.5;
  EXPECT_FALSE(s.Problem().empty());
  s.view_ratio = 1;
  EXPECT_TRUE(s.Problem().empty());
}

}  // namespace
}  // namespace occ
