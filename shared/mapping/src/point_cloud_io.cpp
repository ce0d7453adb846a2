#include "adit/mapping/map_import.hpp"

#include <lzf.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>

namespace adit::mapping {
namespace {

// Reads text lines (without the end of line) from a byte buffer and tells where binary data
// starts after them.
class LineReader {
 public:
  explicit LineReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  bool next(std::string& line) {
    if (pos_ >= bytes_.size()) return false;
    const auto* begin = bytes_.data() + pos_;
    const auto* end = bytes_.data() + bytes_.size();
    const auto* nl = std::find(begin, end, std::uint8_t{'\n'});
    line.assign(reinterpret_cast<const char*>(begin), static_cast<std::size_t>(nl - begin));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos_ = static_cast<std::size_t>(nl - bytes_.data()) + (nl == end ? 0 : 1);
    return true;
  }
  [[nodiscard]] std::size_t position() const { return pos_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_{0};
};

std::vector<std::string> split(const std::string& line) {
  std::istringstream in(line);
  return {std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
}

double parse_number(const std::string& token, std::string_view what) {
  double v = 0.0;
  const auto* first = token.data();
  const auto* last = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last) {
    // from_chars does not accept "nan"/"inf" spelled by some writers; strtod does.
    char* end = nullptr;
    v = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || token.empty()) {
      throw std::invalid_argument(std::string(what) + ": '" + token + "' is not a number");
    }
  }
  return v;
}

// A decimal count up to `limit` (named `limit_name` in the error).
std::size_t parse_count(const std::string& token, std::string_view what, std::size_t limit,
                        std::string_view limit_name) {
  std::size_t v = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec == std::errc::result_out_of_range ||
      (ec == std::errc() && ptr == token.data() + token.size() && v > limit)) {
    throw std::invalid_argument(std::string(what) + ": " + token + " is over the limit of " +
                                std::to_string(limit) + " (" + std::string(limit_name) + ")");
  }
  if (ec != std::errc() || ptr != token.data() + token.size()) {
    throw std::invalid_argument(std::string(what) + ": '" + token +
                                "' is not a count (a decimal integer)");
  }
  return v;
}

std::size_t parse_points(const std::string& token, std::string_view what) {
  return parse_count(token, what, kMaxImportPoints, "kMaxImportPoints");
}

void check_point(const Vec3& p, std::size_t index, std::string_view what) {
  if (!p.allFinite()) {
    throw std::invalid_argument(std::string(what) + ": point " + std::to_string(index) +
                                " has a NaN or infinite coordinate");
  }
}

// A scalar of `size` bytes and PCD type letter / PLY type, read little endian.
enum class Scalar { kInt, kUint, kFloat };

double read_scalar(const std::uint8_t* p, Scalar type, std::size_t size) {
  switch (type) {
    case Scalar::kFloat:
      if (size == 4) {
        float f;
        std::memcpy(&f, p, 4);
        return f;
      } else {
        double d;
        std::memcpy(&d, p, 8);
        return d;
      }
    case Scalar::kInt: {
      std::int64_t v = 0;
      std::memcpy(&v, p, size);
      const int shift = static_cast<int>(64 - 8 * size);
      return static_cast<double>(
          static_cast<std::int64_t>(static_cast<std::uint64_t>(v) << shift) >> shift);
    }
    case Scalar::kUint: {
      std::uint64_t v = 0;
      std::memcpy(&v, p, size);
      return static_cast<double>(v);
    }
  }
  return 0.0;
}

// A text value as the declared binary type holds it (float32 text parses to a float).
double as_stored(double v, Scalar type, std::size_t size) {
  return type == Scalar::kFloat && size == 4 ? static_cast<double>(static_cast<float>(v)) : v;
}

struct PcdField {
  std::string name;
  std::size_t size{4};
  Scalar type{Scalar::kFloat};
  std::size_t count{1};
};

bool valid_scalar(Scalar type, std::size_t size) {
  if (type == Scalar::kFloat) return size == 4 || size == 8;
  return size == 1 || size == 2 || size == 4 || size == 8;
}

std::vector<std::uint8_t> to_bytes(const std::string& s) { return {s.begin(), s.end()}; }

std::string float_text(float v) {
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  static_cast<void>(ec);
  return {buf, ptr};
}

void check_cloud_to_write(std::span<const Vec3> points, std::string_view what) {
  if (points.empty()) throw std::invalid_argument(std::string(what) + ": the cloud is empty");
  for (std::size_t i = 0; i < points.size(); ++i) check_point(points[i], i, what);
}

}  // namespace

std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::invalid_argument("map file '" + file.string() + "' cannot be opened");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) throw std::invalid_argument("map file '" + file.string() + "' cannot be read");
  return bytes;
}

// ---------------------------------------------------------------- PCD

std::vector<Vec3> parse_pcd(std::span<const std::uint8_t> bytes) {
  constexpr std::string_view what = "pcd";
  LineReader reader(bytes);
  std::vector<PcdField> fields;
  std::size_t width = 0;
  std::size_t height = 1;
  std::optional<std::size_t> points_decl;
  std::string data;
  std::string line;
  bool saw_version_or_fields = false;
  while (data.empty() && reader.next(line)) {
    const auto tok = split(line);
    if (tok.empty() || tok[0][0] == '#') continue;  // blank (or only spaces), comment
    const std::string& key = tok[0];
    if (key == "VERSION") {
      saw_version_or_fields = true;
    } else if (key == "FIELDS") {
      saw_version_or_fields = true;
      fields.clear();
      for (std::size_t i = 1; i < tok.size(); ++i) fields.push_back({tok[i]});
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (tok.size() != fields.size() + 1) {
        throw std::invalid_argument("pcd: wrong header: " + key + " has " +
                                    std::to_string(tok.size() - 1) + " entries for " +
                                    std::to_string(fields.size()) + " FIELDS");
      }
      for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::string& v = tok[i + 1];
        if (key == "SIZE") {
          fields[i].size = parse_count(v, "pcd SIZE", 8, "a scalar of 1, 2, 4 or 8 bytes");
        } else if (key == "COUNT") {
          fields[i].count = parse_count(v, "pcd COUNT", kMaxPcdFieldCount, "kMaxPcdFieldCount");
        } else if (v == "F" || v == "I" || v == "U") {
          fields[i].type = v == "F" ? Scalar::kFloat : v == "I" ? Scalar::kInt : Scalar::kUint;
        } else {
          throw std::invalid_argument("pcd: wrong header: TYPE '" + v + "'; accepted: F, I, U");
        }
      }
    } else if (key == "WIDTH" && tok.size() == 2) {
      width = parse_points(tok[1], "pcd WIDTH");
    } else if (key == "HEIGHT" && tok.size() == 2) {
      height = parse_points(tok[1], "pcd HEIGHT");
    } else if (key == "POINTS" && tok.size() == 2) {
      points_decl = parse_points(tok[1], "pcd POINTS");
    } else if (key == "VIEWPOINT") {
    } else if (key == "DATA" && tok.size() == 2) {
      data = tok[1];
    } else {
      throw std::invalid_argument("pcd: wrong header: unexpected line '" + line.substr(0, 40) +
                                  "' (not a PCD v0.7 header)");
    }
  }
  if (!saw_version_or_fields || data.empty()) {
    throw std::invalid_argument("pcd: wrong header: no FIELDS/DATA lines (not a PCD file?)");
  }
  std::array<int, 3> xyz{-1, -1, -1};
  std::size_t step = 0;
  std::size_t values_per_point = 0;
  std::vector<std::size_t> value_offset;  // first value index of each field
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const PcdField& f = fields[i];
    if (!valid_scalar(f.type, f.size) || f.count == 0) {
      throw std::invalid_argument("pcd: wrong header: field '" + f.name + "' has SIZE " +
                                  std::to_string(f.size) + " / COUNT " + std::to_string(f.count) +
                                  " not valid for its TYPE");
    }
    if (f.name == "x") xyz[0] = static_cast<int>(i);
    if (f.name == "y") xyz[1] = static_cast<int>(i);
    if (f.name == "z") xyz[2] = static_cast<int>(i);
    value_offset.push_back(values_per_point);
    values_per_point += f.count;
    step += f.size * f.count;
  }
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) {
    throw std::invalid_argument("pcd: wrong header: FIELDS must include x, y and z");
  }
  // Both at most kMaxImportPoints: the product does not overflow.
  const std::size_t n = points_decl.value_or(width * height);
  if (n > kMaxImportPoints) {
    throw std::invalid_argument("pcd: WIDTH x HEIGHT " + std::to_string(n) +
                                " is over the limit of " + std::to_string(kMaxImportPoints) +
                                " points (kMaxImportPoints)");
  }
  if (n != width * height) {
    throw std::invalid_argument("pcd: wrong header: POINTS " + std::to_string(n) +
                                " != WIDTH x HEIGHT " + std::to_string(width * height));
  }
  if (n == 0) throw std::invalid_argument("pcd: the cloud is empty (POINTS 0)");
  if (data != "ascii" && data != "binary" && data != "binary_compressed") {
    throw std::invalid_argument("pcd: wrong header: DATA '" + data +
                                "'; accepted: ascii, binary, binary_compressed");
  }

  const std::size_t data_pos = reader.position();
  const std::size_t available = bytes.size() - data_pos;
  // Counts are checked against the data before anything of their size is allocated.
  if (data == "ascii" && n > (available + 1) / (2 * values_per_point)) {  // last line: no \n
    throw std::invalid_argument("pcd: truncated: POINTS " + std::to_string(n) + " of " +
                                std::to_string(values_per_point) + " values need at least " +
                                std::to_string(n * 2 * values_per_point) + " bytes, the data has " +
                                std::to_string(available));
  }
  if (data == "binary" && available != n * step) {
    throw std::invalid_argument(
        std::string(available < n * step ? "pcd: truncated: " : "pcd: inconsistent: ") +
        std::to_string(available) + " data bytes, POINTS " + std::to_string(n) + " x " +
        std::to_string(step) + " bytes per point = " + std::to_string(n * step) +
        (available < n * step ? "" : " (the data holds more than POINTS says)"));
  }
  std::vector<Vec3> out(data == "ascii" || data == "binary" ? n : 0);
  if (data == "ascii") {
    std::size_t i = 0;
    while (i < n && reader.next(line)) {
      const auto tok = split(line);
      if (tok.empty()) continue;
      if (tok.size() != values_per_point) {
        throw std::invalid_argument("pcd: point " + std::to_string(i) + " has " +
                                    std::to_string(tok.size()) + " values, expected " +
                                    std::to_string(values_per_point));
      }
      for (int a = 0; a < 3; ++a) {
        const auto fi = static_cast<std::size_t>(xyz[a]);
        out[i][a] = as_stored(parse_number(tok[value_offset[fi]], "pcd value"), fields[fi].type,
                              fields[fi].size);
      }
      check_point(out[i], i, what);
      ++i;
    }
    if (i < n) {
      throw std::invalid_argument("pcd: truncated: " + std::to_string(i) + " of " +
                                  std::to_string(n) + " points present");
    }
    while (reader.next(line)) {
      if (!split(line).empty()) {
        throw std::invalid_argument("pcd: inconsistent: the data holds more than POINTS " +
                                    std::to_string(n) + " points");
      }
    }
    return out;
  }
  std::vector<std::uint8_t> raw;
  const std::uint8_t* base = bytes.data() + data_pos;
  if (data == "binary_compressed") {
    if (available < 8) throw std::invalid_argument("pcd: truncated: no compressed sizes");
    std::uint32_t packed = 0;
    std::uint32_t unpacked = 0;
    std::memcpy(&packed, base, 4);
    std::memcpy(&unpacked, base + 4, 4);
    if (packed > available - 8) {
      throw std::invalid_argument("pcd: truncated: compressed data of " + std::to_string(packed) +
                                  " bytes, " + std::to_string(available - 8) + " present");
    }
    // Writers pad the file with zeros after the compressed data (PCL: 3,468 bytes in the
    // Jinchuan scan); anything else there is data POINTS does not account for.
    if (std::any_of(base + 8 + packed, base + available, [](std::uint8_t c) { return c != 0; })) {
      throw std::invalid_argument("pcd: inconsistent: " + std::to_string(available - 8 - packed) +
                                  " bytes after the compressed data of " + std::to_string(packed) +
                                  " bytes are not zero padding");
    }
    if (unpacked != n * step) {
      throw std::invalid_argument("pcd: corrupt: uncompressed size " + std::to_string(unpacked) +
                                  " != POINTS x point size " + std::to_string(n * step));
    }
    // LZF stores at most 264 bytes in a 3-byte back reference: a bigger claim is corrupt, and
    // is refused before allocating it.
    if (unpacked / 88 > packed + 1) {
      throw std::invalid_argument("pcd: corrupt: " + std::to_string(packed) +
                                  " bytes of LZF data cannot hold " + std::to_string(unpacked));
    }
    raw.resize(unpacked);
    out.resize(n);
    const unsigned got = lzf_decompress(base + 8, packed, raw.data(), unpacked);
    if (got != unpacked) {
      throw std::invalid_argument("pcd: corrupt: LZF data does not decompress to " +
                                  std::to_string(unpacked) + " bytes");
    }
    // binary_compressed stores each field for all points in turn (column-major).
    for (int a = 0; a < 3; ++a) {
      const auto fi = static_cast<std::size_t>(xyz[a]);
      std::size_t column = 0;
      for (std::size_t j = 0; j < fi; ++j) column += fields[j].size * fields[j].count * n;
      const PcdField& f = fields[fi];
      for (std::size_t i = 0; i < n; ++i) {
        out[i][a] = read_scalar(raw.data() + column + i * f.size * f.count, f.type, f.size);
      }
    }
  } else {
    for (int a = 0; a < 3; ++a) {
      const auto fi = static_cast<std::size_t>(xyz[a]);
      std::size_t offset = 0;
      for (std::size_t j = 0; j < fi; ++j) offset += fields[j].size * fields[j].count;
      for (std::size_t i = 0; i < n; ++i) {
        out[i][a] = read_scalar(base + i * step + offset, fields[fi].type, fields[fi].size);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) check_point(out[i], i, what);
  return out;
}

std::vector<std::uint8_t> write_pcd(std::span<const Vec3> points, PcdEncoding encoding) {
  check_cloud_to_write(points, "pcd");
  const std::size_t n = points.size();
  const char* data = encoding == PcdEncoding::kAscii    ? "ascii"
                     : encoding == PcdEncoding::kBinary ? "binary"
                                                        : "binary_compressed";
  std::string out =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\n"
      "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
      std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
      "\nDATA " + data + "\n";
  if (encoding == PcdEncoding::kAscii) {
    for (const Vec3& p : points) {
      out += float_text(static_cast<float>(p.x())) + ' ' + float_text(static_cast<float>(p.y())) +
             ' ' + float_text(static_cast<float>(p.z())) + '\n';
    }
    return to_bytes(out);
  }
  std::vector<float> values(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t a = 0; a < 3; ++a) {
      const auto v = static_cast<float>(points[i][static_cast<Eigen::Index>(a)]);
      // binary: interleaved x y z per point; binary_compressed: one column per field.
      values[encoding == PcdEncoding::kBinary ? 3 * i + a : a * n + i] = v;
    }
  }
  std::vector<std::uint8_t> bytes = to_bytes(out);
  const auto* raw = reinterpret_cast<const std::uint8_t*>(values.data());
  const std::size_t raw_size = values.size() * sizeof(float);
  if (encoding == PcdEncoding::kBinary) {
    bytes.insert(bytes.end(), raw, raw + raw_size);
    return bytes;
  }
  std::vector<std::uint8_t> packed(raw_size + raw_size / 16 + 64);
  const unsigned packed_size = lzf_compress(raw, static_cast<unsigned>(raw_size), packed.data(),
                                            static_cast<unsigned>(packed.size()));
  if (packed_size == 0) throw std::runtime_error("pcd: LZF compression failed");
  const auto sizes =
      std::array<std::uint32_t, 2>{packed_size, static_cast<std::uint32_t>(raw_size)};
  const auto* s = reinterpret_cast<const std::uint8_t*>(sizes.data());
  bytes.insert(bytes.end(), s, s + 8);
  bytes.insert(bytes.end(), packed.begin(), packed.begin() + packed_size);
  return bytes;
}

// ---------------------------------------------------------------- PLY

namespace {

struct PlyProperty {
  std::string name;
  Scalar type{Scalar::kFloat};
  std::size_t size{4};
  bool list{false};
  Scalar count_type{Scalar::kUint};
  std::size_t count_size{1};
};

struct PlyElement {
  std::string name;
  std::size_t count{0};
  std::vector<PlyProperty> properties;
};

std::pair<Scalar, std::size_t> ply_type(const std::string& t) {
  if (t == "char" || t == "int8") return {Scalar::kInt, 1};
  if (t == "uchar" || t == "uint8") return {Scalar::kUint, 1};
  if (t == "short" || t == "int16") return {Scalar::kInt, 2};
  if (t == "ushort" || t == "uint16") return {Scalar::kUint, 2};
  if (t == "int" || t == "int32") return {Scalar::kInt, 4};
  if (t == "uint" || t == "uint32") return {Scalar::kUint, 4};
  if (t == "float" || t == "float32") return {Scalar::kFloat, 4};
  if (t == "double" || t == "float64") return {Scalar::kFloat, 8};
  throw std::invalid_argument("ply: wrong header: property type '" + t +
                              "'; accepted: (u)char, (u)short, (u)int, float, double and the "
                              "(u)int8..float64 spellings");
}

}  // namespace

std::vector<Vec3> parse_ply(std::span<const std::uint8_t> bytes) {
  constexpr std::string_view what = "ply";
  LineReader reader(bytes);
  std::string line;
  if (!reader.next(line) || line != "ply") {
    throw std::invalid_argument("ply: wrong header: the first line must be 'ply'");
  }
  std::string format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (!ended && reader.next(line)) {
    const auto tok = split(line);
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "format" && tok.size() >= 2) {
      format = tok[1];
    } else if (tok[0] == "element" && tok.size() == 3) {
      elements.push_back({tok[1], parse_points(tok[2], "ply element '" + tok[1] + "' count"), {}});
    } else if (tok[0] == "property" && !elements.empty() && tok.size() >= 3) {
      PlyProperty p;
      if (tok[1] == "list" && tok.size() == 5) {
        p.list = true;
        std::tie(p.count_type, p.count_size) = ply_type(tok[2]);
        std::tie(p.type, p.size) = ply_type(tok[3]);
        p.name = tok[4];
      } else if (tok.size() == 3) {
        std::tie(p.type, p.size) = ply_type(tok[1]);
        p.name = tok[2];
      } else {
        throw std::invalid_argument("ply: wrong header: bad property line '" + line + "'");
      }
      elements.back().properties.push_back(p);
    } else if (tok[0] == "end_header") {
      ended = true;
    } else {
      throw std::invalid_argument("ply: wrong header: unexpected line '" + line.substr(0, 40) +
                                  "'");
    }
  }
  if (!ended) throw std::invalid_argument("ply: truncated header (no end_header)");
  if (format != "ascii" && format != "binary_little_endian") {
    throw std::invalid_argument("ply: format '" + format +
                                "' not supported; accepted: ascii, binary_little_endian");
  }
  const auto vertex = std::find_if(elements.begin(), elements.end(),
                                   [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex == elements.end()) throw std::invalid_argument("ply: no 'vertex' element");
  std::array<int, 3> xyz{-1, -1, -1};
  for (std::size_t i = 0; i < vertex->properties.size(); ++i) {
    const PlyProperty& p = vertex->properties[i];
    for (int a = 0; a < 3; ++a) {
      if (p.name == std::string(1, static_cast<char>('x' + a)) && !p.list)
        xyz[a] = static_cast<int>(i);
    }
  }
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) {
    throw std::invalid_argument("ply: the vertex element lacks scalar x, y or z");
  }
  if (vertex->count == 0) throw std::invalid_argument("ply: the cloud is empty (0 vertices)");
  // The records up to the vertices must fit in the data before the points are allocated: an
  // ascii record is a line (the vertex's of at least two bytes per value), a binary one at
  // least its scalars and list counts.
  const std::size_t remaining = bytes.size() - reader.position();
  std::size_t need_min = 0;
  for (auto e = elements.begin(); e != std::next(vertex); ++e) {
    std::size_t record = 0;
    for (const PlyProperty& p : e->properties) {
      record += format == "ascii" ? 2 : p.list ? p.count_size : p.size;
    }
    if (format == "ascii") record = std::max<std::size_t>(record, 1);
    need_min += e->count * record;  // <= 5e7 records x (properties x 8) bytes each
  }
  if (need_min > remaining + 1) {  // + 1: the last line may lack its end of line
    throw std::invalid_argument("ply: truncated: the elements up to 'vertex' (" +
                                std::to_string(vertex->count) + " vertices) need at least " +
                                std::to_string(need_min) + " bytes, the data has " +
                                std::to_string(remaining));
  }

  std::vector<Vec3> out(vertex->count);
  if (format == "ascii") {
    for (auto e = elements.begin(); e != std::next(vertex); ++e) {
      for (std::size_t i = 0; i < e->count; ++i) {
        if (!reader.next(line)) {
          throw std::invalid_argument("ply: truncated: element '" + e->name + "' has " +
                                      std::to_string(i) + " of " + std::to_string(e->count) +
                                      " records");
        }
        if (e != vertex) continue;
        const auto tok = split(line);
        if (tok.size() < e->properties.size()) {
          throw std::invalid_argument("ply: vertex " + std::to_string(i) + " has " +
                                      std::to_string(tok.size()) + " values, expected " +
                                      std::to_string(e->properties.size()));
        }
        for (int a = 0; a < 3; ++a) {
          const PlyProperty& p = e->properties[static_cast<std::size_t>(xyz[a])];
          out[i][a] = as_stored(parse_number(tok[static_cast<std::size_t>(xyz[a])], "ply value"),
                                p.type, p.size);
        }
        check_point(out[i], i, what);
      }
    }
    return out;
  }
  std::size_t pos = reader.position();
  const auto need = [&](std::size_t n, const std::string& element) {
    if (pos + n > bytes.size()) {
      throw std::invalid_argument("ply: truncated: binary data ends inside element '" + element +
                                  "'");
    }
  };
  for (auto e = elements.begin(); e != std::next(vertex); ++e) {
    for (std::size_t i = 0; i < e->count; ++i) {
      for (std::size_t k = 0; k < e->properties.size(); ++k) {
        const PlyProperty& p = e->properties[k];
        if (p.list) {
          need(p.count_size, e->name);
          const double count = read_scalar(bytes.data() + pos, p.count_type, p.count_size);
          pos += p.count_size;
          if (!(count >= 0.0) || count > static_cast<double>(bytes.size() - pos)) {
            throw std::invalid_argument("ply: truncated: a list of element '" + e->name +
                                        "' claims " + std::to_string(count) + " entries");
          }
          const auto len = static_cast<std::size_t>(count) * p.size;
          need(len, e->name);
          pos += len;
          continue;
        }
        need(p.size, e->name);
        if (e == vertex) {
          for (int a = 0; a < 3; ++a) {
            if (static_cast<int>(k) == xyz[a])
              out[i][a] = read_scalar(bytes.data() + pos, p.type, p.size);
          }
        }
        pos += p.size;
      }
      if (e == vertex) check_point(out[i], i, what);
    }
  }
  return out;
}

std::vector<std::uint8_t> write_ply(std::span<const Vec3> points, PlyEncoding encoding) {
  check_cloud_to_write(points, "ply");
  std::string out = std::string("ply\nformat ") +
                    (encoding == PlyEncoding::kAscii ? "ascii" : "binary_little_endian") +
                    " 1.0\nelement vertex " + std::to_string(points.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  if (encoding == PlyEncoding::kAscii) {
    for (const Vec3& p : points) {
      out += float_text(static_cast<float>(p.x())) + ' ' + float_text(static_cast<float>(p.y())) +
             ' ' + float_text(static_cast<float>(p.z())) + '\n';
    }
    return to_bytes(out);
  }
  std::vector<std::uint8_t> bytes = to_bytes(out);
  for (const Vec3& p : points) {
    for (int a = 0; a < 3; ++a) {
      const auto v = static_cast<float>(p[a]);
      const auto* b = reinterpret_cast<const std::uint8_t*>(&v);
      bytes.insert(bytes.end(), b, b + 4);
    }
  }
  return bytes;
}

// ---------------------------------------------------------------- OBJ

Mesh parse_obj(std::span<const std::uint8_t> bytes) {
  LineReader reader(bytes);
  Mesh mesh;
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::int64_t> face;
  while (reader.next(line)) {
    ++line_no;
    const auto tok = split(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string where = "obj line " + std::to_string(line_no);
    if (tok[0] == "v") {
      if (tok.size() < 4 || tok.size() > 5) {
        throw std::invalid_argument(where + ": a 'v' record needs x y z [w]");
      }
      const Vec3 v(parse_number(tok[1], where), parse_number(tok[2], where),
                   parse_number(tok[3], where));
      check_point(v, mesh.vertices.size(), "obj vertex");
      if (mesh.vertices.size() == kMaxImportPoints) {
        throw std::invalid_argument(where + ": more than " + std::to_string(kMaxImportPoints) +
                                    " vertices (kMaxImportPoints)");
      }
      mesh.vertices.push_back(v);
    } else if (tok[0] == "f") {
      if (tok.size() < 4) throw std::invalid_argument(where + ": a face needs at least 3 vertices");
      face.clear();
      for (std::size_t i = 1; i < tok.size(); ++i) {
        const std::string idx = tok[i].substr(0, tok[i].find('/'));
        std::int64_t k = 0;
        const auto [ptr, ec] = std::from_chars(idx.data(), idx.data() + idx.size(), k);
        if (ec != std::errc() || ptr != idx.data() + idx.size() || k == 0) {
          throw std::invalid_argument(where + ": bad vertex index '" + tok[i] + "'");
        }
        const auto nv = static_cast<std::int64_t>(mesh.vertices.size());
        const std::int64_t zero_based = k > 0 ? k - 1 : nv + k;
        if (zero_based < 0 || zero_based >= nv) {
          throw std::invalid_argument(where + ": vertex index " + std::to_string(k) +
                                      " out of range (" + std::to_string(nv) + " vertices so far)");
        }
        face.push_back(zero_based);
      }
      if (mesh.triangles.size() + face.size() - 2 > kMaxImportPoints) {
        throw std::invalid_argument(where + ": more than " + std::to_string(kMaxImportPoints) +
                                    " triangles (kMaxImportPoints)");
      }
      for (std::size_t i = 1; i + 1 < face.size(); ++i) {
        mesh.triangles.push_back({static_cast<std::uint32_t>(face[0]),
                                  static_cast<std::uint32_t>(face[i]),
                                  static_cast<std::uint32_t>(face[i + 1])});
      }
    }
    // Other records (vn, vt, o, g, s, usemtl, mtllib, l, ...) carry no surface.
  }
  if (mesh.triangles.empty()) throw std::invalid_argument("obj: the mesh has no faces");
  return mesh;
}

std::vector<Vec3> sample_surface(const Mesh& mesh, double spacing_m) {
  if (!std::isfinite(spacing_m) || spacing_m <= 0.0) {
    throw std::invalid_argument("sample_surface: spacing_m must be finite and > 0");
  }
  std::vector<Vec3> out;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices.at(t[0]);
    const Vec3& b = mesh.vertices.at(t[1]);
    const Vec3& c = mesh.vertices.at(t[2]);
    const double longest = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing_m)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        out.push_back(a + (b - a) * (static_cast<double>(i) / n) +
                      (c - a) * (static_cast<double>(j) / n));
      }
    }
  }
  return out;
}

}  // namespace adit::mapping
