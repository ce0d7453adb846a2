// JsonWriter: the text it writes is JSON that reads back to the values written.

#include "adit/server/json_writer.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <string>

namespace adit::server {
namespace {

using nlohmann::json;

TEST(JsonWriter, NestsObjectsAndArraysWithCommasWhereTheyBelong) {
  std::string out;
  JsonWriter w(out);
  w.begin_object().key("a").begin_array().end_array().key("b").begin_object().end_object();
  w.key("c").begin_array().value(1).begin_object().member("d", true).end_object().null();
  w.end_array().end_object();
  EXPECT_EQ(out, R"({"a":[],"b":{},"c":[1,{"d":true},null]})");
}

TEST(JsonWriter, EscapesStringsAndPassesUtf8Through) {
  std::string text = "quote \" backslash \\ newline \n tab \t cr \r bell \a nul ";
  text.push_back('\0');
  text += " Fréchet </script>";
  std::string out;
  JsonWriter(out).begin_object().member(text, text).end_object();
  const json back = json::parse(out);
  ASSERT_TRUE(back.contains(text));
  EXPECT_EQ(back[text], text);
  EXPECT_NE(out.find("\\u0007"), std::string::npos);
  EXPECT_NE(out.find("\\u0000"), std::string::npos);
}

TEST(JsonWriter, DoublesReadBackExactlyStayFloatsAndNonFiniteIsNull) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1e9, 1e9);
  std::string out;
  JsonWriter w(out);
  w.begin_array();
  std::vector<double> values = {0.0,
                                -0.0,
                                1.0,
                                3.0,
                                0.1,
                                1e300,
                                -1e-300,
                                1797551649.5858195,
                                std::numeric_limits<double>::denorm_min()};
  for (int k = 0; k < 1000; ++k) values.push_back(u(rng));
  for (const double v : values) w.value(v);
  w.value(std::nan("")).value(std::numeric_limits<double>::infinity()).end_array();
  const json back = json::parse(out);
  ASSERT_EQ(back.size(), values.size() + 2);
  for (std::size_t k = 0; k < values.size(); ++k) {
    EXPECT_TRUE(back[k].is_number_float()) << back[k].dump();
    EXPECT_EQ(back[k].get<double>(), values[k]);
  }
  EXPECT_TRUE(back[values.size()].is_null());
  EXPECT_TRUE(back[values.size() + 1].is_null());
}

TEST(JsonWriter, IntegersOptionalsAndRawText) {
  std::string out;
  JsonWriter w(out);
  w.begin_object()
      .member("min", std::numeric_limits<std::int64_t>::min())
      .member("max", std::numeric_limits<std::uint64_t>::max())
      .member("u32", std::uint32_t{7})
      .member("none", std::optional<double>())
      .member("some", std::optional<std::int64_t>(3))
      .key("raw")
      .raw(R"({"x":[1,2]})")
      .end_object();
  const json back = json::parse(out);
  EXPECT_EQ(back["min"].get<std::int64_t>(), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(back["max"].get<std::uint64_t>(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(back["u32"], 7);
  EXPECT_TRUE(back["none"].is_null());
  EXPECT_EQ(back["some"], 3);
  EXPECT_EQ(back["raw"]["x"][1], 2);
}

}  // namespace
}  // namespace adit::server
