#include "adit/core/frechet.hpp"

#include "core_test_helpers.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <random>

namespace adit::core {
namespace {

using test::expect_invalid;

Path curve_from_json(const nlohmann::json& j) {
  Path out;
  for (const auto& p : j) {
    out.emplace_back(p.at(0).get<double>(), p.at(1).get<double>(),
                     p.size() > 2 ? p.at(2).get<double>() : 0.0);
  }
  return out;
}

Path random_curve(std::mt19937& rng, std::size_t n) {
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  Path out;
  for (std::size_t i = 0; i < n; ++i) out.emplace_back(u(rng), u(rng), u(rng));
  return out;
}

TEST(DiscreteFrechet, MatchesEveryPublishedTestVector) {
  ADIT_REQUIRE_DATA(file, "frechet/discrete_frechet_test_vectors.json");
  std::ifstream in(file);
  const auto doc = nlohmann::json::parse(in);
  ASSERT_GE(doc.at("cases").size(), 12u);
  for (const auto& c : doc.at("cases")) {
    SCOPED_TRACE(c.at("id").get<std::string>());
    const Path p = curve_from_json(c.at("P"));
    const Path q = curve_from_json(c.at("Q"));
    const double got = discrete_frechet(p, q);
    EXPECT_NEAR(got, c.at("recomputed_eiter_mannila").get<double>(), 1e-9);
    if (c.at("expected_is_asserted_in_source").get<bool>()) {
      EXPECT_NEAR(got, c.at("expected").get<double>(), 1e-9);
    }
  }
  for (const auto& c : doc.at("error_cases_in_frechetdist")) {
    const Path p = curve_from_json(c.at("P"));
    const Path q = curve_from_json(c.at("Q"));
    expect_invalid([&] { (void)discrete_frechet(p, q); }, "at least one point");
  }
}

TEST(DiscreteFrechet, IsASymmetricMetricOnRandomCurves) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> len(1, 40);
  for (int trial = 0; trial < 200; ++trial) {
    const Path a = random_curve(rng, len(rng));
    const Path b = random_curve(rng, len(rng));
    const Path c = random_curve(rng, len(rng));
    const double ab = discrete_frechet(a, b);
    EXPECT_EQ(ab, discrete_frechet(b, a));
    EXPECT_EQ(discrete_frechet(a, a), 0.0);
    EXPECT_LE(discrete_frechet(a, c), ab + discrete_frechet(b, c) + 1e-12);
    // Both curves start and end together: bounded below by the endpoint distances.
    EXPECT_GE(ab, (a.front() - b.front()).norm());
    EXPECT_GE(ab, (a.back() - b.back()).norm());
  }
}

TEST(DiscreteFrechet, RejectsNonFinitePointsNamingThePath) {
  expect_invalid([] { (void)discrete_frechet({{0, 0, 0}}, {{0, NAN, 0}}); }, "path Q[0]");
  expect_invalid([] { (void)discrete_frechet({}, {{0, 0, 0}}); }, "path P");
}

TEST(DeviationScore, GrowsWithTheDistanceAndCrossesOneHalfAtOneMetre) {
  EXPECT_EQ(deviation_score(0.0), 0.0);
  EXPECT_DOUBLE_EQ(deviation_score(1.0), 0.5);
  EXPECT_DOUBLE_EQ(deviation_score(3.0), 0.75);
  EXPECT_LT(deviation_score(0.99), 0.5);
  EXPECT_GT(deviation_score(1.01), 0.5);
  EXPECT_LT(deviation_score(1e9), 1.0);
  expect_invalid([] { (void)deviation_score(-0.1); }, ">= 0");
  expect_invalid([] { (void)deviation_score(INFINITY); }, "frechet distance");
}

TEST(ResampleByArcLength, PlacesPointsEveryStepAndKeepsTheEnd) {
  const Path line{{0, 0, 0}, {0.3, 0, 0}, {4, 0, 0}, {4, 2.5, 0}};
  const Path r = resample_by_arc_length(line, 1.0);
  ASSERT_EQ(r.size(), 8u);  // 0..6 m every metre, then the end at 6.5 m
  for (std::size_t i = 0; i + 2 < r.size(); ++i) {
    EXPECT_NEAR((r[i + 1] - r[i]).norm(), 1.0, 1e-12) << i;  // the corner at 4 m is a sample
  }
  EXPECT_NEAR((r[7] - r[6]).norm(), 0.5, 1e-12);
  EXPECT_TRUE(r[5].isApprox(Vec3(4, 1, 0), 1e-12));
  EXPECT_TRUE(r.back().isApprox(Vec3(4, 2.5, 0), 1e-12));
  EXPECT_EQ(resample_by_arc_length({{1, 2, 3}, {1, 2, 3}}, 0.5).size(), 1u);
  expect_invalid([] { (void)resample_by_arc_length({{0, 0, 0}}, 0.0); }, "resampling step");
  expect_invalid([] { (void)resample_by_arc_length({}, 1.0); }, "resampled path");
}

TEST(ResampleByArcLength, RemovesTheEffectOfUnequalSampling) {
  // The same 10 m segment, sampled at 10 cm and with only its two ends.
  Path dense;
  for (int i = 0; i <= 100; ++i) dense.emplace_back(0.1 * i, 0, 0);
  const Path sparse{{0, 0, 0}, {10, 0, 0}};
  EXPECT_NEAR(discrete_frechet(dense, sparse), 5.0, 1e-9);  // sampling alone: 5 m apart
  EXPECT_NEAR(resampled_frechet(dense, sparse, 0.1), 0.0, 1e-9);
  // A real offset survives resampling.
  const Path shifted{{0, 1, 0}, {10, 1, 0}};
  EXPECT_NEAR(resampled_frechet(dense, shifted, 0.25), 1.0, 1e-9);
}

}  // namespace
}  // namespace adit::core
