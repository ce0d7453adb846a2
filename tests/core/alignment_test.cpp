#include "adit/core/alignment.hpp"

#include "core_test_helpers.hpp"
#include "test_support.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <string>

namespace adit::core {
namespace {

using test::expect_invalid;

// Coordinates of the ATOM/HETATM records of a PDB file (columns 31-38, 39-46, 47-54), Angstrom.
Path read_pdb(const std::filesystem::path& file) {
  std::ifstream in(file);
  Path out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("ATOM", 0) != 0 && line.rfind("HETATM", 0) != 0) continue;
    out.emplace_back(std::stod(line.substr(30, 8)), std::stod(line.substr(38, 8)),
                     std::stod(line.substr(46, 8)));
  }
  return out;
}

nlohmann::json charnley_checks() {
  const auto file = adit::test::data_file("alignment/alignment_reference_values.json");
  std::ifstream in(*file);
  return nlohmann::json::parse(in).at("charnley_rmsd");
}

const nlohmann::json& check_named(const nlohmann::json& checks, const std::string& test) {
  for (const auto& c : checks) {
    if (c.at("test").get<std::string>() == test) return c;
  }
  throw std::runtime_error("no check " + test);
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

Path random_points(std::mt19937& rng, std::size_t count) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Path out;
  for (std::size_t i = 0; i < count; ++i) out.emplace_back(u(rng), u(rng), u(rng));
  return out;
}

Path transformed(const Path& p, const Eigen::Matrix3d& r, const Vec3& t) {
  Path out;
  for (const auto& x : p) out.push_back(r * x + t);
  return out;
}

double frobenius(const Path& p) {
  double s = 0.0;
  for (const auto& x : p) s += x.squaredNorm();
  return std::sqrt(s);
}

// Eigen's own umeyama test: exact data, relative Frobenius residual below 40 epsilon.
TEST(AlignPaths, RecoversRandomRigidTransformsExactly) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<std::size_t> count(40, 500);
  std::uniform_real_distribution<double> t50(-50.0, 50.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix3d r = random_rotation(rng);
    const Vec3 t(t50(rng), t50(rng), t50(rng));
    const Path src = random_points(rng, count(rng));
    const Path dst = transformed(src, r, t);
    const Alignment a = align_paths(src, dst, AlignmentMode::kRigid3d);
    EXPECT_EQ(a.kind, AlignmentKind::kRigid3d);
    const double residual = a.rmse_after * std::sqrt(static_cast<double>(src.size()));
    EXPECT_LT(residual / frobenius(dst), 40.0 * std::numeric_limits<double>::epsilon());
    EXPECT_LT((a.transform.rotation - r).norm(), 1e-12);
    EXPECT_LT((a.transform.translation - t).norm(), 1e-11);
    EXPECT_GT(a.rmse_before, 1.0);
  }
}

TEST(AlignPaths, YawOnlyRecoversARotationAboutUpAndIgnoresTilt) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> angle(-3.1, 3.1);
  for (int trial = 0; trial < 20; ++trial) {
    const double yaw = angle(rng);
    const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).matrix();
    const Vec3 t(3, -2, 0.5);
    const Path src = random_points(rng, 30);
    const Alignment a = align_paths(src, transformed(src, r, t), AlignmentMode::kYawOnly);
    EXPECT_EQ(a.kind, AlignmentKind::kYawOnly);
    EXPECT_NEAR(wrap_angle(a.transform.yaw() - yaw), 0.0, 1e-12);
    EXPECT_LT(a.rmse_after, 1e-12);
  }
  // A pure roll is no yaw: the best yaw-only fit keeps the rotation at identity.
  const Path src = random_points(rng, 30);
  const Eigen::Matrix3d roll = Eigen::AngleAxisd(0.3, Vec3::UnitX()).matrix();
  const Alignment a =
      align_paths(src, transformed(src, roll, Vec3::Zero()), AlignmentMode::kYawOnly);
  EXPECT_EQ(a.kind, AlignmentKind::kYawOnly);
  EXPECT_TRUE((a.transform.rotation * Vec3::UnitZ()).isApprox(Vec3::UnitZ(), 1e-12));
  EXPECT_GT(a.rmse_after, 0.01);
  EXPECT_LE(a.rmse_after, a.rmse_before);
}

TEST(AlignPaths, CharnleyProteinRmsdMatchesThePublishedValue) {
  ADIT_REQUIRE_DATA(p_file, "alignment/charnley_rmsd/ci2_1.pdb");
  ADIT_REQUIRE_DATA(q_file, "alignment/charnley_rmsd/ci2_2.pdb");
  ADIT_REQUIRE_DATA(json_file, "alignment/alignment_reference_values.json");
  const auto ref = charnley_checks();
  const Path p = read_pdb(p_file);
  const Path q = read_pdb(q_file);
  ASSERT_EQ(p.size(), 1064u);
  ASSERT_EQ(q.size(), 1064u);
  const Alignment a = align_paths(p, q, AlignmentMode::kRigid3d);
  EXPECT_EQ(a.kind, AlignmentKind::kRigid3d);
  const auto& rmsd = check_named(ref.at("checks"), "test_kabash_algorith_rmsd");
  EXPECT_NEAR(a.rmse_after, rmsd.at("expected").get<double>(), 0.5e-4);  // 11.7768
  EXPECT_NEAR(a.rmse_after, rmsd.at("recomputed").get<double>(), 1e-9);
  const auto& extra = ref.at("extra_recomputed_not_in_rmsd_tests");
  EXPECT_NEAR(a.rmse_before, extra.at("ci2_1_vs_ci2_2_rmsd_without_any_fit").get<double>(), 1e-9);
  // rmsd's U maps row vectors (P_c U = Q_c): our column-vector rotation is its transpose.
  const auto& u_rows = extra.at("centred_kabsch_U_rows_(P_c @ U ~= Q_c)");
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(a.transform.rotation(j, i), u_rows.at(i).at(j).get<double>(), 1e-9);
    }
  }
}

TEST(AlignPaths, CharnleyRotatedTranslatedCopyFitsBack) {
  ADIT_REQUIRE_DATA(p_file, "alignment/charnley_rmsd/ci2_1r+t.pdb");
  ADIT_REQUIRE_DATA(q_file, "alignment/charnley_rmsd/ci2_1.pdb");
  ADIT_REQUIRE_DATA(json_file, "alignment/alignment_reference_values.json");
  const auto ref = charnley_checks();
  const auto& fit = check_named(ref.at("checks"), "test_kabash_fit_pdb");
  const Path p = read_pdb(p_file);
  const Path q = read_pdb(q_file);
  const Alignment a = align_paths(p, q, AlignmentMode::kRigid3d);
  EXPECT_NEAR(a.rmse_after, fit.at("recomputed_rmsd_after_fit").get<double>(), 1e-9);
  const Vec3 first = a.transform.apply(p[0]);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(first[k], fit.at("expected").at(k).get<double>(), 0.5e-2);
    EXPECT_NEAR(first[k], fit.at("recomputed_fit_point0").at(k).get<double>(), 1e-9);
  }
}

TEST(AlignPaths, NearCollinearInputFallsBackToTranslation) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1e-6);
  const Vec3 dir = Vec3(1, 2, 0.5).normalized();
  Path line;
  for (int i = 0; i < 8; ++i) line.push_back(dir * (1.1 * i) + Vec3(noise(rng), noise(rng), 0));
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.2, Vec3::UnitZ()).matrix();
  const Vec3 t(1.5, -0.5, 0.2);
  const Path target = transformed(line, r, t);
  const Alignment a = align_paths(line, target, AlignmentMode::kRigid3d);
  EXPECT_EQ(a.kind, AlignmentKind::kTranslationOnly);
  EXPECT_TRUE(a.transform.rotation.isIdentity(0.0));
  Vec3 ms = Vec3::Zero();
  Vec3 mt = Vec3::Zero();
  for (std::size_t i = 0; i < line.size(); ++i) {
    ms += line[i];
    mt += target[i];
  }
  EXPECT_TRUE(a.transform.translation.isApprox((mt - ms) / 8.0, 1e-12));
  EXPECT_LE(a.rmse_after, a.rmse_before);
  // A shifted copy of the line is recovered exactly by the translation.
  const Path shifted = transformed(line, Eigen::Matrix3d::Identity(), t);
  EXPECT_LT(align_paths(line, shifted, AlignmentMode::kRigid3d).rmse_after, 1e-12);
  // A single point and a vertical line (no horizontal extent for a yaw) are degenerate too.
  EXPECT_EQ(align_paths({{1, 1, 1}}, {{2, 2, 2}}, AlignmentMode::kRigid3d).kind,
            AlignmentKind::kTranslationOnly);
  EXPECT_EQ(
      align_paths({{0, 0, 0}, {0, 0, 1}}, {{1, 0, 0}, {1, 0, 1}}, AlignmentMode::kYawOnly).kind,
      AlignmentKind::kTranslationOnly);
  // The same line is not degenerate for a yaw-only fit: the horizontal rotation is recovered.
  const Alignment yaw = align_paths(line, target, AlignmentMode::kYawOnly);
  EXPECT_EQ(yaw.kind, AlignmentKind::kYawOnly);
  EXPECT_NEAR(yaw.transform.yaw(), 0.2, 1e-5);
}

TEST(AlignPaths, RejectsInvalidInputNamingTheField) {
  expect_invalid([] { (void)align_paths({}, {}, AlignmentMode::kRigid3d); }, "alignment source");
  expect_invalid(
      [] {
        (void)align_paths({{0, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}, AlignmentMode::kRigid3d);
      },
      "same number of points");
  expect_invalid(
      [] {
        (void)align_paths({{0, 0, 0}}, {{NAN, 0, 0}}, AlignmentMode::kYawOnly);
      },
      "alignment target[0]");
  expect_invalid(
      [] {
        (void)align_paths({{0, 0, 0}}, {{0, 0, 0}}, AlignmentMode::kRigid3d, 1.0);
      },
      "collinear_tolerance");
  expect_invalid([] { (void)rmse({{0, 0, 0}}, {}); }, "rmse path B");
  EXPECT_DOUBLE_EQ(rmse({{0, 0, 0}, {0, 0, 0}}, {{3, 4, 0}, {0, 0, 0}}), std::sqrt(12.5));
}

}  // namespace
}  // namespace adit::core
