// The pose-candidate generator: counts per case, reflections, rotations
// proper unless reflected, and both layouts' order.
#include "vtkShapeSimPoseCandidates.h"

#include "vtkDoubleArray.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkTable.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>
#include <vector>

namespace
{
using Mat = std::array<double, 9>;

const double Distinct[3] = { 1.0, 2.0, 3.0 };
const double Cylinder[3] = { 1.0, 1.01, 2.0 }; // first two close: about z
const double Disc[3] = { 1.0, 2.0, 2.02 };     // last two close: about x
const double Ball[3] = { 1.0, 1.01, 1.02 };

struct Rows
{
  std::vector<Mat> Rotations;
  std::vector<int> Proper, Base;
  std::vector<std::array<int, 3>> Flips;
  std::vector<double> Angles;
};

Rows Read(vtkTable* table)
{
  Rows rows;
  auto* rotation = vtkDoubleArray::SafeDownCast(table->GetColumnByName("rotation"));
  auto* proper = vtkIntArray::SafeDownCast(table->GetColumnByName("proper"));
  auto* base = vtkIntArray::SafeDownCast(table->GetColumnByName("base"));
  auto* flip = vtkIntArray::SafeDownCast(table->GetColumnByName("flip"));
  auto* angle = vtkDoubleArray::SafeDownCast(table->GetColumnByName("sweep_angle"));
  EXPECT_TRUE(rotation && proper && base && flip && angle);
  if (!(rotation && proper && base && flip && angle))
  {
    return rows;
  }
  EXPECT_EQ(rotation->GetNumberOfComponents(), 9);
  EXPECT_EQ(flip->GetNumberOfComponents(), 3);
  for (vtkIdType i = 0; i < table->GetNumberOfRows(); ++i)
  {
    Mat m;
    rotation->GetTypedTuple(i, m.data());
    rows.Rotations.push_back(m);
    rows.Proper.push_back(proper->GetValue(i));
    rows.Base.push_back(base->GetValue(i));
    std::array<int, 3> s;
    flip->GetTypedTuple(i, s.data());
    rows.Flips.push_back(s);
    rows.Angles.push_back(angle->GetValue(i));
  }
  return rows;
}

Rows Generate(vtkShapeSimPoseCandidates* generator, const double a[3], const double b[3])
{
  vtkNew<vtkTable> table;
  generator->Generate(a, b, table);
  return Read(table);
}

double Determinant(const Mat& m)
{
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

// Orthonormal, with det +1 exactly when flagged proper.
void ExpectRotations(const Rows& rows)
{
  for (size_t r = 0; r < rows.Rotations.size(); ++r)
  {
    const Mat& m = rows.Rotations[r];
    for (int i = 0; i < 3; ++i)
    {
      for (int j = 0; j < 3; ++j)
      {
        double dot = 0;
        for (int k = 0; k < 3; ++k)
        {
          dot += m[3 * i + k] * m[3 * j + k];
        }
        EXPECT_NEAR(dot, i == j ? 1.0 : 0.0, 1e-12) << "row " << r;
      }
    }
    EXPECT_NEAR(Determinant(m), rows.Proper[r] ? 1.0 : -1.0, 1e-12) << "row " << r;
  }
}

size_t DistinctRotations(const Rows& rows)
{
  std::set<std::array<long long, 9>> keys;
  for (const Mat& m : rows.Rotations)
  {
    std::array<long long, 9> key;
    for (int i = 0; i < 9; ++i)
    {
      key[i] = std::llround(m[i] * 1e6);
    }
    keys.insert(key);
  }
  return keys.size();
}

bool IsIdentity(const Mat& m)
{
  return m == Mat{ 1, 0, 0, 0, 1, 0, 0, 0, 1 };
}
}

TEST(PoseCandidates, DefaultsAndCases)
{
  vtkNew<vtkShapeSimPoseCandidates> generator;
  EXPECT_EQ(generator->GetSymmetryTolerance(), 0.05);
  EXPECT_EQ(generator->GetSweepStep(), 5.0);
  EXPECT_EQ(generator->GetSphericalSamples(), 512);
  EXPECT_FALSE(generator->GetAllowReflection());
  EXPECT_EQ(generator->GetOrder(), vtkShapeSimPoseCandidates::FlipsInnermost);

  EXPECT_EQ(generator->GetCase(Distinct, Distinct), vtkShapeSimPoseCandidates::Distinct);
  EXPECT_EQ(generator->GetCase(Cylinder, Distinct), vtkShapeSimPoseCandidates::Cylindrical);
  EXPECT_EQ(generator->GetCase(Distinct, Disc), vtkShapeSimPoseCandidates::Cylindrical);
  EXPECT_EQ(generator->GetCase(Ball, Distinct), vtkShapeSimPoseCandidates::Spherical);
  // One close pair in each shape makes the pair spherical.
  EXPECT_EQ(generator->GetCase(Cylinder, Disc), vtkShapeSimPoseCandidates::Spherical);
  EXPECT_EQ(generator->GetSymmetryAxis(Cylinder, Cylinder), 2);
  EXPECT_EQ(generator->GetSymmetryAxis(Disc, Disc), 0);
  EXPECT_EQ(generator->GetSymmetryAxis(Distinct, Distinct), -1);
  EXPECT_EQ(generator->GetSymmetryAxis(Ball, Ball), -1);
  EXPECT_STREQ(
    vtkShapeSimPoseCandidates::GetCaseName(vtkShapeSimPoseCandidates::Cylindrical), "cylindrical");

  // The tolerance is relative to the larger moment, strict.
  const double justClose[3] = { 0.951, 1.0, 3.0 };
  const double justApart[3] = { 0.949, 1.0, 3.0 };
  EXPECT_EQ(generator->GetCase(justClose, Distinct), vtkShapeSimPoseCandidates::Cylindrical);
  EXPECT_EQ(generator->GetCase(justApart, Distinct), vtkShapeSimPoseCandidates::Distinct);
  generator->SetSymmetryTolerance(0.0);
  EXPECT_EQ(generator->GetCase(Ball, Ball), vtkShapeSimPoseCandidates::Distinct);
}

TEST(PoseCandidates, DistinctFlips)
{
  vtkNew<vtkShapeSimPoseCandidates> generator;
  for (int order :
    { vtkShapeSimPoseCandidates::FlipsInnermost, vtkShapeSimPoseCandidates::SweepOutermost })
  {
    SCOPED_TRACE(order);
    generator->SetOrder(order);
    generator->AllowReflectionOff();
    Rows rows = Generate(generator, Distinct, Distinct);
    ASSERT_EQ(rows.Rotations.size(), 4u);
    ExpectRotations(rows);
    EXPECT_TRUE(IsIdentity(rows.Rotations[0])); // the unflipped pose first
    // diag(+,+,+), (-,-,+), (-,+,-), (+,-,-): sign bits x, y, z in binary order.
    EXPECT_EQ(rows.Rotations[1], (Mat{ -1, 0, 0, 0, -1, 0, 0, 0, 1 }));
    EXPECT_EQ(rows.Rotations[2], (Mat{ -1, 0, 0, 0, 1, 0, 0, 0, -1 }));
    EXPECT_EQ(rows.Rotations[3], (Mat{ 1, 0, 0, 0, -1, 0, 0, 0, -1 }));
    for (double angle : rows.Angles)
    {
      EXPECT_TRUE(std::isnan(angle));
    }

    generator->AllowReflectionOn();
    rows = Generate(generator, Distinct, Distinct);
    ASSERT_EQ(rows.Rotations.size(), 8u);
    ExpectRotations(rows);
    int improper = 0;
    for (size_t r = 0; r < rows.Rotations.size(); ++r)
    {
      improper += rows.Proper[r] ? 0 : 1;
      // Binary order of the sign bits, reflections included.
      const Mat& m = rows.Rotations[r];
      EXPECT_EQ(m[0] < 0, (r & 1) != 0);
      EXPECT_EQ(m[4] < 0, (r & 2) != 0);
      EXPECT_EQ(m[8] < 0, (r & 4) != 0);
    }
    EXPECT_EQ(improper, 4);
  }
}

TEST(PoseCandidates, CylindricalSweep)
{
  vtkNew<vtkShapeSimPoseCandidates> generator;
  // A full turn at 5 degrees, flipped: 72 rotations about z and 72 that
  // also turn z over (the flips of the other bases and the swap repeat them).
  Rows rows = Generate(generator, Cylinder, Distinct);
  EXPECT_EQ(rows.Rotations.size(), 144u);
  EXPECT_EQ(DistinctRotations(rows), 144u);
  ExpectRotations(rows);
  EXPECT_TRUE(IsIdentity(rows.Rotations[0]));
  for (size_t r = 0; r < rows.Rotations.size(); ++r)
  {
    EXPECT_TRUE(std::isfinite(rows.Angles[r]));
    EXPECT_NEAR(std::abs(rows.Rotations[r][8]), 1.0, 1e-15) << "the z axis stays on z";
    // Grouped by base: non-decreasing base numbers, and every row is its
    // flip times the base's rotation.
    if (r > 0)
    {
      EXPECT_GE(rows.Base[r], rows.Base[r - 1]);
    }
    size_t first = r;
    while (first > 0 && rows.Base[first - 1] == rows.Base[r])
    {
      --first;
    }
    for (int i = 0; i < 9; ++i)
    {
      EXPECT_EQ(rows.Flips[r][i / 3] * rows.Rotations[r][i],
        rows.Flips[first][i / 3] * rows.Rotations[first][i]);
    }
  }
  // About x when the last two moments are close.
  rows = Generate(generator, Disc, Disc);
  EXPECT_EQ(rows.Rotations.size(), 144u);
  for (const Mat& m : rows.Rotations)
  {
    EXPECT_NEAR(std::abs(m[0]), 1.0, 1e-15);
  }

  generator->AllowReflectionOn();
  rows = Generate(generator, Cylinder, Cylinder);
  EXPECT_EQ(rows.Rotations.size(), 288u);
  ExpectRotations(rows);

  // The refinement's extra angle: a new base with its flips; an angle on
  // the sweep adds nothing.
  generator->AllowReflectionOff();
  vtkNew<vtkTable> table;
  generator->Generate(Cylinder, Cylinder, table);
  const int lastBase = Read(table).Base.back();
  EXPECT_EQ(generator->AppendSweepRotation(2, 0.0, table), 0);
  EXPECT_EQ(generator->AppendSweepRotation(2, 2.5 * M_PI / 180.0, table), 4);
  rows = Read(table);
  ASSERT_EQ(rows.Rotations.size(), 148u);
  EXPECT_EQ(rows.Base.back(), lastBase + 1);
  EXPECT_NEAR(rows.Angles.back(), 2.5 * M_PI / 180.0, 1e-15);
  ExpectRotations(rows);
}

TEST(PoseCandidates, LayoutsCoverTheSameSweep)
{
  // At a step dividing 90 degrees both layouts list the same rotations; the
  // matcher's (SweepOutermost) keeps the repeats: 8 signed permutations of
  // the close axes times 6 angles of a half turn.
  vtkNew<vtkShapeSimPoseCandidates> generator;
  generator->SetSweepStep(30.0);
  const Rows inner = Generate(generator, Cylinder, Distinct);
  generator->SetOrder(vtkShapeSimPoseCandidates::SweepOutermost);
  const Rows outer = Generate(generator, Cylinder, Distinct);
  EXPECT_EQ(inner.Rotations.size(), 24u);
  EXPECT_EQ(outer.Rotations.size(), 48u);
  EXPECT_EQ(DistinctRotations(outer), 24u);
  Rows both = inner;
  both.Rotations.insert(both.Rotations.end(), outer.Rotations.begin(), outer.Rotations.end());
  EXPECT_EQ(DistinctRotations(both), 24u);
  ExpectRotations(outer);
  // Permutations first (the identity's signs, then the swap of x and y),
  // then each turned by 30, 60, ... degrees.
  EXPECT_TRUE(IsIdentity(outer.Rotations[0]));
  for (int r = 4; r < 8; ++r)
  {
    EXPECT_EQ(outer.Rotations[r][0], 0.0);
    EXPECT_EQ(std::abs(outer.Rotations[r][1]), 1.0);
  }
  for (int r = 0; r < 48; ++r)
  {
    EXPECT_NEAR(outer.Angles[r], (r / 8) * M_PI / 6, 1e-12);
  }
}

TEST(PoseCandidates, SphericalPermutationsAndSamples)
{
  vtkNew<vtkShapeSimPoseCandidates> generator;
  Rows rows = Generate(generator, Ball, Ball);
  // 24 axis permutations, then 512 samples with their 4 flips.
  EXPECT_EQ(rows.Rotations.size(), 24u + 4u * 512u);
  EXPECT_EQ(DistinctRotations(rows), rows.Rotations.size());
  ExpectRotations(rows);
  for (int r = 0; r < 24; ++r)
  {
    for (double v : rows.Rotations[r])
    {
      EXPECT_TRUE(v == 0.0 || v == 1.0 || v == -1.0);
    }
  }
  generator->SetSphericalSamples(0);
  EXPECT_EQ(Generate(generator, Ball, Ball).Rotations.size(), 24u);
  generator->AllowReflectionOn();
  rows = Generate(generator, Ball, Ball);
  EXPECT_EQ(rows.Rotations.size(), 48u);
  ExpectRotations(rows);

  // The matcher's layout: permutations by moment closeness, the identity's
  // signs first, then the swaps of adjacent axes.
  generator->AllowReflectionOff();
  generator->SetOrder(vtkShapeSimPoseCandidates::SweepOutermost);
  rows = Generate(generator, Ball, Ball);
  ASSERT_EQ(rows.Rotations.size(), 24u);
  EXPECT_TRUE(IsIdentity(rows.Rotations[0]));
  EXPECT_EQ(std::abs(rows.Rotations[4][1]), 1.0); // x <-> y
  EXPECT_EQ(std::abs(rows.Rotations[8][0]), 1.0); // then y <-> z
  EXPECT_EQ(std::abs(rows.Rotations[8][5]), 1.0);
  generator->SetSphericalSamples(16);
  rows = Generate(generator, Ball, Ball);
  EXPECT_EQ(rows.Rotations.size(), 24u + 4u * 16u);
  ExpectRotations(rows);
  // GenerateRotations gives the same rotations.
  std::vector<double> flat;
  generator->GenerateRotations(Ball, Ball, flat);
  ASSERT_EQ(flat.size(), 9 * rows.Rotations.size());
  for (size_t r = 0; r < rows.Rotations.size(); ++r)
  {
    for (int i = 0; i < 9; ++i)
    {
      EXPECT_EQ(flat[9 * r + i], rows.Rotations[r][i]);
    }
  }
}
