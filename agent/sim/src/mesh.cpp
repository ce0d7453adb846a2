#include "adit/sim/mesh.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace adit::sim {

void TriangleMesh::append(const TriangleMesh& other) {
  const auto shift = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles)
    triangles.push_back({t[0] + shift, t[1] + shift, t[2] + shift});
}

Eigen::AlignedBox3d TriangleMesh::bounds() const {
  Eigen::AlignedBox3d box;
  for (const auto& v : vertices) box.extend(v);
  return box;
}

double TriangleMesh::area() const {
  double sum = 0.0;
  for (const auto& t : triangles) {
    sum += 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  }
  return sum;
}

void TriangleMesh::validate(const std::string& what) const {
  if (triangles.empty()) throw std::invalid_argument(what + ": mesh has no triangle");
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite()) {
      throw std::invalid_argument(what + ": vertex " + std::to_string(i) + " is not finite");
    }
  }
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (const auto index : triangles[i]) {
      if (index >= vertices.size()) {
        throw std::invalid_argument(what + ": triangle " + std::to_string(i) + " indexes vertex " +
                                    std::to_string(index) + " of " +
                                    std::to_string(vertices.size()));
      }
    }
  }
}

TriangleMesh make_oriented_box(const core::Vec3& centre, const core::Vec3& half, double yaw) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, core::Vec3::UnitZ()).toRotationMatrix();
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    const core::Vec3 corner((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                            (i & 4) ? half.z() : -half.z());
    m.vertices.push_back(centre + r * corner);
  }
  // Two triangles per face, counter-clockwise seen from outside.
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

TriangleMesh make_box(const Eigen::AlignedBox3d& box) {
  return make_oriented_box(box.center(), 0.5 * box.sizes(), 0.0);
}

void write_obj(const TriangleMesh& mesh, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write OBJ file " + path.string());
  out << "# Adit scenario mesh: " << mesh.vertices.size() << " vertices, " << mesh.triangles.size()
      << " triangles, metres, world frame (z up)\n";
  out.precision(9);
  for (const auto& v : mesh.vertices) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : mesh.triangles) {
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  }
  out.flush();
  if (!out) throw std::runtime_error("cannot write OBJ file " + path.string());
}

TriangleMesh read_obj(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read OBJ file " + path.string());
  TriangleMesh mesh;
  std::string line;
  std::size_t line_no = 0;
  const auto fail = [&](const std::string& why) {
    throw std::invalid_argument("OBJ file " + path.string() + " line " + std::to_string(line_no) +
                                ": " + why);
  };
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream s(line);
    std::string tag;
    if (!(s >> tag) || tag[0] == '#') continue;
    if (tag == "v") {
      core::Vec3 v;
      if (!(s >> v.x() >> v.y() >> v.z()) || !v.allFinite()) {
        fail("a vertex needs three finite coordinates ('v x y z')");
      }
      mesh.vertices.push_back(v);
    } else if (tag == "f") {
      std::vector<std::uint32_t> face;
      std::string item;
      while (s >> item) {
        char* end = nullptr;
        const long index = std::strtol(item.c_str(), &end, 10);
        if (end == item.c_str() || (*end != '\0' && *end != '/') || index == 0) {
          fail("bad face index '" + item + "' (accepted: 1-based or negative integers)");
        }
        const long resolved =
            index > 0 ? index - 1 : static_cast<long>(mesh.vertices.size()) + index;
        if (resolved < 0 || resolved >= static_cast<long>(mesh.vertices.size())) {
          fail("face index " + item + " refers to a vertex not defined before it");
        }
        face.push_back(static_cast<std::uint32_t>(resolved));
      }
      if (face.size() < 3) fail("a face needs at least three vertices");
      for (std::size_t i = 1; i + 1 < face.size(); ++i) {
        mesh.triangles.push_back({face[0], face[i], face[i + 1]});
      }
    }
  }
  return mesh;
}

}  // namespace adit::sim
