// STL reading and writing. Binary: 80-byte header, uint32 count, 50 bytes per triangle
// (normal, 3 vertices as little-endian float32, uint16 attribute). ASCII: "solid" ...
// "facet normal" / "outer loop" / 3 x "vertex" / "endloop" / "endfacet" ... "endsolid".
// The stored normals are ignored: walls are two-sided and normals come from the geometry.
#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "wurster/geometry/mesh.hpp"

namespace wurster::geometry {

namespace {

constexpr std::size_t kHeader = 84;
constexpr std::size_t kRecord = 50;

std::uint32_t le_u32(const std::string& b, std::size_t at) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(b[at])) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 8U |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 2])) << 16U |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 3])) << 24U;
}

float le_f32(const std::string& b, std::size_t at) { return std::bit_cast<float>(le_u32(b, at)); }

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFU));
}

void put_f32(std::string& out, double v) {
  put_u32(out, std::bit_cast<std::uint32_t>(static_cast<float>(v)));
}

// True if the bytes look like text: binary files that happen to start with "solid" have
// control bytes (zeros in the count and the attributes, at least).
bool looks_like_text(const std::string& b) {
  return std::none_of(b.begin(), b.end(), [](char ch) {
    const auto u = static_cast<unsigned char>(ch);
    return u == 0 || (u < 32 && u != '\n' && u != '\r' && u != '\t' && u != '\f' && u != '\v');
  });
}

bool starts_with_solid(const std::string& b) {
  std::size_t i = 0;
  while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i]))) ++i;
  if (b.size() - i < 5) return false;
  std::string word = b.substr(i, 5);
  std::transform(word.begin(), word.end(), word.begin(), [](char ch) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  });
  return word == "solid" &&
         (i + 5 == b.size() || std::isspace(static_cast<unsigned char>(b[i + 5])));
}

std::vector<Triangle> parse_binary(const std::string& b, const std::string& src, double scale) {
  if (b.size() < kHeader) {
    throw GeometryError(src + ": binary STL: file has " + std::to_string(b.size()) +
                        " bytes, less than the 84-byte header (80 bytes + triangle count)");
  }
  const std::size_t n = le_u32(b, 80);
  const std::size_t expected = kHeader + kRecord * n;
  if (b.size() != expected) {
    std::ostringstream os;
    os << src << ": binary STL: header (byte offset 80) declares " << n
       << " triangles = " << expected << " bytes, but the file has " << b.size() << " bytes";
    if (b.size() < expected) {
      const std::size_t k = (b.size() - kHeader) / kRecord;
      os << "; triangle " << k << " at byte offset " << kHeader + kRecord * k << " is truncated";
    } else {
      os << "; " << b.size() - expected << " trailing bytes after the last triangle";
    }
    throw GeometryError(os.str());
  }
  if (n == 0) throw GeometryError(src + ": binary STL: header declares 0 triangles");
  std::vector<Triangle> tris(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t at = kHeader + kRecord * k;
    for (std::size_t v = 0; v < 3; ++v) {
      for (std::size_t d = 0; d < 3; ++d) {
        const std::size_t off = at + 12 + 12 * v + 4 * d;
        const float f = le_f32(b, off);
        if (!std::isfinite(f)) {
          std::ostringstream os;
          os << src << ": binary STL: triangle " << k << " (byte offset " << at << "): vertex " << v
             << " coordinate "
             << "xyz"[d] << " at byte offset " << off << " is not a finite number";
          throw GeometryError(os.str());
        }
        tris[k][v][static_cast<Eigen::Index>(d)] = static_cast<double>(f) * scale;
      }
    }
  }
  return tris;
}

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> w;
  std::istringstream is(line);
  std::string t;
  while (is >> t) w.push_back(t);
  return w;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](char ch) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  });
  return s;
}

std::vector<Triangle> parse_ascii(const std::string& b, const std::string& src, double scale) {
  enum class State { kTop, kSolid, kFacet, kLoop, kEndLoop };
  State st = State::kTop;
  std::vector<Triangle> tris;
  Triangle tri;
  int nvert = 0;
  std::size_t line_no = 0;
  std::size_t solid_line = 0;
  std::size_t facet_line = 0;
  std::string line;
  std::istringstream in(b);
  auto fail = [&](const std::string& what) -> void {
    throw GeometryError(src + ":" + std::to_string(line_no) + ": ASCII STL: " + what);
  };
  auto number = [&](const std::string& word, const char* what) {
    const char* first = word.data();
    const char* last = word.data() + word.size();
    if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
    double v = 0.0;
    const auto r = std::from_chars(first, last, v);
    if (r.ec != std::errc() || r.ptr != last)
      fail(std::string(what) + " '" + word + "' is not a number");
    if (!std::isfinite(v)) fail(std::string(what) + " '" + word + "' is not finite");
    return v;
  };
  while (std::getline(in, line)) {
    ++line_no;
    const auto w = split_words(line);
    if (w.empty()) continue;
    const std::string key = lower(w[0]);
    const std::string found =
        "found '" + line.substr(0, std::min<std::size_t>(line.size(), 60)) + "'";
    switch (st) {
      case State::kTop:
        if (key != "solid") fail("expected 'solid [name]', " + found);
        st = State::kSolid;
        solid_line = line_no;
        break;
      case State::kSolid:
        if (key == "endsolid") {
          st = State::kTop;
        } else if (key == "facet") {
          if (w.size() != 5 || lower(w[1]) != "normal")
            fail("expected 'facet normal nx ny nz', " + found);
          for (std::size_t i = 2; i < 5; ++i) (void)number(w[i], "facet normal component");
          st = State::kFacet;
          facet_line = line_no;
        } else {
          fail("expected 'facet normal nx ny nz' or 'endsolid', " + found);
        }
        break;
      case State::kFacet:
        if (w.size() != 2 || key != "outer" || lower(w[1]) != "loop")
          fail("expected 'outer loop', " + found);
        st = State::kLoop;
        nvert = 0;
        break;
      case State::kLoop:
        if (key == "vertex") {
          if (w.size() != 4) {
            fail("'vertex' needs 3 coordinates, " + std::to_string(w.size() - 1) + " given");
          }
          if (nvert == 3) {
            fail("facet started at line " + std::to_string(facet_line) +
                 " has more than 3 vertices (only triangles are allowed)");
          }
          for (int d = 0; d < 3; ++d) {
            tri[static_cast<std::size_t>(nvert)][d] =
                number(w[static_cast<std::size_t>(d) + 1], "vertex coordinate") * scale;
          }
          ++nvert;
        } else if (key == "endloop") {
          if (nvert != 3) {
            fail("facet started at line " + std::to_string(facet_line) + " has " +
                 std::to_string(nvert) + " vertices, a triangle needs 3");
          }
          st = State::kEndLoop;
        } else {
          fail("expected 'vertex x y z' or 'endloop', " + found);
        }
        break;
      case State::kEndLoop:
        if (key != "endfacet") fail("expected 'endfacet', " + found);
        tris.push_back(tri);
        st = State::kSolid;
        break;
    }
  }
  if (st != State::kTop) {
    const std::string where =
        st == State::kSolid
            ? "solid started at line " + std::to_string(solid_line) + " (missing 'endsolid')"
            : "facet started at line " + std::to_string(facet_line);
    fail("unexpected end of file inside the " + where);
  }
  if (tris.empty()) throw GeometryError(src + ": ASCII STL: no facets");
  return tris;
}

}  // namespace

std::vector<Triangle> parse_stl(const std::string& bytes, const std::string& source, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw GeometryError(source + ": STL scale must be finite and > 0");
  }
  if (bytes.size() >= kHeader && bytes.size() == kHeader + kRecord * le_u32(bytes, 80)) {
    return parse_binary(bytes, source, scale);
  }
  if (starts_with_solid(bytes) && looks_like_text(bytes)) return parse_ascii(bytes, source, scale);
  return parse_binary(bytes, source, scale);  // throws with the size mismatch
}

std::vector<Triangle> read_stl(const std::string& path, double scale) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw GeometryError(path + ": cannot open STL file (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw GeometryError(path + ": read error");
  return parse_stl(ss.str(), path, scale);
}

namespace {

Eigen::Vector3d unit_normal(const Triangle& t) {
  const Eigen::Vector3d n = (t[1] - t[0]).cross(t[2] - t[0]);
  const double l = n.norm();
  return l > 0.0 ? Eigen::Vector3d(n / l) : Eigen::Vector3d::Zero();
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw GeometryError(path + ": cannot create STL file (" + std::strerror(errno) + ")");
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f) throw GeometryError(path + ": write error");
}

}  // namespace

void write_stl_binary(const std::string& path, const std::vector<Triangle>& triangles) {
  std::string out(80, ' ');
  const std::string title = "wurster binary STL";
  std::copy(title.begin(), title.end(), out.begin());
  put_u32(out, static_cast<std::uint32_t>(triangles.size()));
  for (const auto& t : triangles) {
    const Eigen::Vector3d n = unit_normal(t);
    for (int d = 0; d < 3; ++d) put_f32(out, n[d]);
    for (const auto& v : t) {
      for (int d = 0; d < 3; ++d) put_f32(out, v[d]);
    }
    out.push_back('\0');
    out.push_back('\0');
  }
  write_file(path, out);
}

void write_stl_ascii(const std::string& path, const std::vector<Triangle>& triangles,
                     const std::string& solid_name) {
  std::ostringstream os;
  os.precision(17);  // round-trips doubles, so shared vertices stay bit-identical
  os << "solid " << solid_name << "\n";
  for (const auto& t : triangles) {
    const Eigen::Vector3d n = unit_normal(t);
    os << "  facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n    outer loop\n";
    for (const auto& v : t) os << "      vertex " << v.x() << ' ' << v.y() << ' ' << v.z() << "\n";
    os << "    endloop\n  endfacet\n";
  }
  os << "endsolid " << solid_name << "\n";
  write_file(path, os.str());
}

}  // namespace wurster::geometry
