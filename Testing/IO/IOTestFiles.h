// Small mesh files the IO tests write themselves: a unit cube [0,1]^3 with
// outward faces, in every format, and broken variants.
#ifndef IOTestFiles_h
#define IOTestFiles_h

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace iotest
{
inline const std::vector<std::array<double, 3>>& CubePoints()
{
  static const std::vector<std::array<double, 3>> points{ { 0, 0, 0 },
    { 1, 0, 0 },
    { 1, 1, 0 },
    { 0, 1, 0 },
    { 0, 0, 1 },
    { 1, 0, 1 },
    { 1, 1, 1 },
    { 0, 1, 1 } };
  return points;
}

// Outward quads (counter-clockwise seen from outside).
inline const std::vector<std::array<int, 4>>& CubeQuads()
{
  static const std::vector<std::array<int, 4>> quads{
    { 0, 3, 2, 1 }, { 4, 5, 6, 7 }, { 0, 1, 5, 4 }, { 3, 7, 6, 2 }, { 0, 4, 7, 3 }, { 1, 2, 6, 5 }
  };
  return quads;
}

inline std::vector<std::array<int, 3>> CubeTriangles()
{
  std::vector<std::array<int, 3>> triangles;
  for (const auto& q : CubeQuads())
  {
    triangles.push_back({ q[0], q[1], q[2] });
    triangles.push_back({ q[0], q[2], q[3] });
  }
  return triangles;
}

inline std::string OutputDir(const std::string& name)
{
  const std::string dir = std::string(SHAPESIM_TEST_OUTPUT) + "/IO/" + name;
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string WriteText(const std::string& path, const std::string& text)
{
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

// Binary STL of the cube; `claimed` overrides the triangle count in the header,
// `keepTriangles` truncates the records written.
inline std::string WriteBinaryStl(const std::string& path,
  const std::string& header = "binary cube",
  std::int64_t claimed = -1,
  std::int64_t keepTriangles = -1,
  float poison = 0.0f,
  bool usePoison = false)
{
  std::ofstream out(path, std::ios::binary);
  char head[80] = {};
  std::memcpy(head, header.data(), std::min<size_t>(header.size(), 80));
  out.write(head, 80);
  const auto triangles = CubeTriangles();
  const std::uint32_t count = claimed >= 0 ? static_cast<std::uint32_t>(claimed)
                                           : static_cast<std::uint32_t>(triangles.size());
  out.write(reinterpret_cast<const char*>(&count), 4);
  const size_t keep = keepTriangles >= 0 ? static_cast<size_t>(keepTriangles) : triangles.size();
  for (size_t t = 0; t < keep; ++t)
  {
    float record[12] = {};
    for (int k = 0; k < 3; ++k)
    {
      for (int c = 0; c < 3; ++c)
      {
        record[3 + 3 * k + c] = static_cast<float>(CubePoints()[triangles[t][k]][c]);
      }
    }
    if (usePoison && t == 5)
    {
      record[4] = poison;
    }
    out.write(reinterpret_cast<const char*>(record), sizeof record);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
  return path;
}

inline std::string AsciiStl(const std::string& coordinateOverride = "")
{
  std::string text = "solid cube\n";
  int t = 0;
  for (const auto& tri : CubeTriangles())
  {
    text += "  facet normal 0 0 0\n    outer loop\n";
    for (int k = 0; k < 3; ++k)
    {
      const auto& p = CubePoints()[tri[k]];
      if (t == 3 && k == 1 && !coordinateOverride.empty())
      {
        text += "      vertex " + coordinateOverride + "\n";
      }
      else
      {
        text += "      vertex " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " +
                std::to_string(p[2]) + "\n";
      }
    }
    text += "    endloop\n  endfacet\n";
    ++t;
  }
  return text + "endsolid cube\n";
}

// OBJ with quads; with `relative`, faces use negative (relative) indices.
inline std::string Obj(bool relative = false,
  const std::string& extraFace = "",
  const std::string& vertexOverride = "")
{
  std::string text = "# cube\no cube\n";
  int i = 0;
  for (const auto& p : CubePoints())
  {
    if (i++ == 2 && !vertexOverride.empty())
    {
      text += "v " + vertexOverride + "\n";
      continue;
    }
    text +=
      "v " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  }
  text += "vn 0 0 1\n";
  for (const auto& q : CubeQuads())
  {
    text += "f";
    for (int k : q)
    {
      text += " " + (relative ? std::to_string(k - 8) : std::to_string(k + 1)) + "//1";
    }
    text += "\n";
  }
  return text + extraFace;
}

inline std::string Off(const std::string& extraFace = "", int declaredFaces = 6)
{
  std::string text = "OFF\n# a cube\n8 " + std::to_string(declaredFaces) + " 12\n";
  for (const auto& p : CubePoints())
  {
    text += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  }
  for (const auto& q : CubeQuads())
  {
    text += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) +
            " " + std::to_string(q[3]) + "\n";
  }
  return text + extraFace;
}

inline std::string AsciiPly(const std::string& vertexOverride = "",
  int badIndex = -1,
  long long declaredVertices = 8)
{
  std::string text = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(declaredVertices) +
                     "\nproperty float x\nproperty float y\nproperty float z\nelement face 6\n"
                     "property list uchar int vertex_indices\nend_header\n";
  int i = 0;
  for (const auto& p : CubePoints())
  {
    if (i++ == 3 && !vertexOverride.empty())
    {
      text += vertexOverride + "\n";
      continue;
    }
    text += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  }
  int f = 0;
  for (const auto& q : CubeQuads())
  {
    text += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " +
            std::to_string(f++ == 2 && badIndex >= 0 ? badIndex : q[2]) + " " +
            std::to_string(q[3]) + "\n";
  }
  return text;
}
}

#endif
