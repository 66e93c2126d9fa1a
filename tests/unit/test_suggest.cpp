// Checks the edit distance and the "did you mean" threshold, because a suggestion that is wrong or
// missing for an ordinary typo makes the unknown-key errors of case files much less useful.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hsdpm/schema/suggest.hpp"

namespace {

using hsdpm::schema::closest;
using hsdpm::schema::edit_distance;

TEST(EditDistance, Basics) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("particles", "particles"), 0u);
  EXPECT_EQ(edit_distance("partcles", "particles"), 1u);   // deletion
  EXPECT_EQ(edit_distance("particlles", "particles"), 1u); // insertion
  EXPECT_EQ(edit_distance("partikles", "particles"), 1u);  // substitution
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

TEST(EditDistance, TranspositionCostsOne) {
  EXPECT_EQ(edit_distance("pratcles", "partcles"), 1u);
  EXPECT_EQ(edit_distance("desnity", "density"), 1u);
  // Optimal string alignment: no substring is edited twice ("CA" -> "ABC" is 3, not 2).
  EXPECT_EQ(edit_distance("CA", "ABC"), 3u);
}

TEST(EditDistance, Symmetric) {
  for (const auto& [a, b] : std::vector<std::pair<std::string, std::string>>{
           {"restitution", "restitusion"}, {"ab", "ba"}, {"gas", "drag"}, {"x", ""}}) {
    EXPECT_EQ(edit_distance(a, b), edit_distance(b, a)) << a << " / " << b;
  }
}

TEST(Closest, SuggestsPlausibleTypos) {
  const std::vector<std::string> keys = {"name", "domain", "particles", "collisions", "gas", "drag", "output"};
  EXPECT_EQ(closest("partcles", keys), "particles");
  EXPECT_EQ(closest("Particles", keys), "particles") << "case-insensitive";
  EXPECT_EQ(closest("domian", keys), "domain");
  EXPECT_EQ(closest("collision", keys), "collisions");
  EXPECT_EQ(closest("gaz", keys), "gas");
  EXPECT_EQ(closest("restitusion", {"restitution", "friction"}), "restitution");
}

TEST(Closest, ThresholdIsMaxOfOneAndAThirdOfTheLength) {
  // 9 letters: up to 3 edits.
  EXPECT_EQ(closest("prtcl_sxx", {"particles"}), "");
  EXPECT_EQ(closest("partclesx", {"particles"}), "particles");
  // short words: one edit.
  EXPECT_EQ(closest("ab", {"abc"}), "abc");
  EXPECT_EQ(closest("ab", {"xyz"}), "");
  EXPECT_EQ(closest("colour", {"count", "placement", "seed"}), "");
}

TEST(Closest, PrefersTheNearestAndTheFirstOnTies) {
  EXPECT_EQ(closest("walls", {"wall", "walls_x"}), "wall");
  EXPECT_EQ(closest("cat", {"bat", "hat"}), "bat");
  EXPECT_EQ(closest("anything", {}), "");
}

}  // namespace
