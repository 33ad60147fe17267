#include "anchoring/world_model.hpp"

#include <gtest/gtest.h>

namespace anchoring {
namespace {

TEST(WorldModel, GeneratesSymbolsPerCategoryLikeThePaper) {
  WorldModel wm({"mug", "fork"});
  EXPECT_EQ(wm[wm.add(Anchor{}, 0)].symbol, "mug1");
  EXPECT_EQ(wm[wm.add(Anchor{}, 0)].symbol, "mug2");
  EXPECT_EQ(wm[wm.add(Anchor{}, 1)].symbol, "fork1");
  EXPECT_EQ(wm[wm.add(Anchor{}, -1)].symbol, "object1");
}

TEST(WorldModel, SkipsSymbolsTakenByExternalFluents) {
  WorldModel wm({"mug"});
  Anchor external;
  external.symbol = "mug1";
  wm.add(external, 0);
  EXPECT_EQ(wm[wm.add(Anchor{}, 0)].symbol, "mug2");
  EXPECT_THROW(wm.add(external, 0), std::invalid_argument);
}

TEST(WorldModel, RemoveKeepsOrderAndIds) {
  WorldModel wm({"mug"});
  for (int i = 0; i < 3; ++i) wm.add(Anchor{}, 0);
  const AnchorId last = wm[2].id;
  wm.remove(1);
  ASSERT_EQ(wm.size(), 2);
  EXPECT_EQ(wm[0].symbol, "mug1");
  EXPECT_EQ(wm[1].symbol, "mug3");
  EXPECT_EQ(wm.find_id(last), 1);
  EXPECT_EQ(wm.find_symbol("mug2"), -1);
  // Ids are never reused.
  EXPECT_GT(wm[wm.add(Anchor{}, 0)].id, last);
}

TEST(AnchorState, NamesRoundTrip) {
  EXPECT_EQ(parse_anchor_state(to_string(AnchorState::kTracked)), AnchorState::kTracked);
  EXPECT_EQ(parse_anchor_state(to_string(AnchorState::kUntracked)), AnchorState::kUntracked);
  EXPECT_THROW(parse_anchor_state("lost"), std::invalid_argument);
}

}  // namespace
}  // namespace anchoring
