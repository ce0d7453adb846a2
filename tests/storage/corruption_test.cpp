// A damaged database file gives a clear StorageError, never a crash.

#include "adit/storage/sqlite_store.hpp"
#include "sqlite_util.hpp"
#include "storage_fixture.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace adit::storage {
namespace {

constexpr std::size_t kPage = 4096;

// A closed, vacuumed database with maps, tasks, a run and its progress.
std::filesystem::path make_database(const adit::test::TempDir& dir) {
  const auto path = dir / "good.db";
  {
    SqliteStore s(path);
    const auto tasks = test::seed(s, 40);
    test::expect_ok(s.put_map_version({test::make_map("mine", 2, 200000), 0.1, {}}, "ops"), "v2");
    const auto m = test::expect_ok(s.create_mission({"m", "mine", 1, tasks, "ops"}, "ops"), "m");
    test::expect_ok(s.create_assignment({"a", m, tasks[0], "spot-1", 1, 0, 1}, "ops"), "a");
    std::vector<core::ProgressSample> samples;
    for (std::uint64_t i = 0; i < 2000; ++i) {
      samples.push_back(test::make_sample("spot-1", "a", 1, i, 0, 0));
    }
    s.append_progress(samples);
  }
  test::exec_sql(path, "VACUUM;");
  return path;
}

void overwrite(const std::filesystem::path& path, std::size_t offset,
               const std::vector<char>& bytes) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(offset));
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void expect_corrupt(const std::filesystem::path& path) {
  try {
    SqliteStore s(path);
    ADD_FAILURE() << "opened a damaged database";
  } catch (const StorageError& e) {
    EXPECT_EQ(e.kind(), StorageErrorKind::kCorrupt) << e.what();
    const std::string what = e.what();
    EXPECT_NE(what.find("refusing database " + path.string()), std::string::npos) << what;
  }
}

class Corruption : public ::testing::TestWithParam<unsigned> {};

TEST_P(Corruption, RandomPagesOverwrittenInACopyAreRefused) {
  adit::test::TempDir dir;
  const auto good = make_database(dir);
  const auto copy = dir / "copy.db";
  std::filesystem::copy_file(good, copy);
  const std::size_t pages = std::filesystem::file_size(copy) / kPage;
  ASSERT_GT(pages, 20U);
  std::mt19937 rng(GetParam());
  std::uniform_int_distribution<std::size_t> page(1, pages - 1);  // page 1 holds the header
  std::uniform_int_distribution<int> byte(0, 255);
  for (int i = 0; i < 3; ++i) {
    std::vector<char> junk(kPage);
    for (auto& b : junk) b = static_cast<char>(byte(rng));
    overwrite(copy, page(rng) * kPage, junk);
  }
  expect_corrupt(copy);
  SqliteStore original(good);  // the original is untouched
  EXPECT_EQ(original.integrity_check(), "ok");
}

INSTANTIATE_TEST_SUITE_P(Seeds, Corruption, ::testing::Values(1U, 2U, 3U, 4U, 5U));

TEST(CorruptFile, ScrambledHeaderTruncationAndNonDatabasesAreRefused) {
  adit::test::TempDir dir;
  const auto good = make_database(dir);

  const auto header = dir / "header.db";
  std::filesystem::copy_file(good, header);
  overwrite(header, 0, std::vector<char>(100, 'x'));
  expect_corrupt(header);

  const auto truncated = dir / "truncated.db";
  std::filesystem::copy_file(good, truncated);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(good) / 2);
  expect_corrupt(truncated);

  const auto text = dir / "notes.db";
  std::ofstream(text) << "these are not the tables you are looking for\n";
  expect_corrupt(text);
}

TEST(CorruptFile, DamagedMapBytesFailTheirChecksum) {
  adit::test::TempDir dir;
  const auto path = make_database(dir);
  test::exec_sql(path, "UPDATE map_versions SET bytes = zeroblob(200000) WHERE version = 2;");
  SqliteStore s(path);
  try {
    static_cast<void>(s.map_blob("mine", 2));
    ADD_FAILURE() << "returned damaged bytes";
  } catch (const StorageError& e) {
    EXPECT_EQ(e.kind(), StorageErrorKind::kCorrupt);
    EXPECT_NE(std::string(e.what()).find("map:mine@2 fails its checksum"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace adit::storage
