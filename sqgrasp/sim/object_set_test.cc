#include "sqgrasp/sim/object_set.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqgrasp/common/angles.h"

namespace sqgrasp::sim {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

const std::string kYcbDir = std::string(SQGRASP_SHARED_DATA_DIR) + "/ycb";

// The YCB set, loaded once (about 2 s).
const std::vector<ObjectType>& YcbSet() {
  static const std::vector<ObjectType> set = LoadObjectSet(kYcbDir);
  return set;
}

// A scratch folder removed at the end of the test.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("sqgrasp_sim_" + name + "_" + std::to_string(std::random_device{}()))) {
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

using Facet = std::array<Eigen::Vector3d, 3>;

// The 12 outward facets of an axis-aligned cube.
std::vector<Facet> CubeFacets(const Eigen::Vector3d& corner, double size) {
  const TriangleMesh box = MakeBox(Eigen::Vector3d::Constant(size), 1.0).visual;
  std::vector<Facet> facets;
  const Eigen::Vector3d shift = corner + Eigen::Vector3d::Constant(0.5 * size);
  for (const Eigen::Vector3i& t : box.triangles) {
    facets.push_back(
        {box.vertices[t[0]] + shift, box.vertices[t[1]] + shift, box.vertices[t[2]] + shift});
  }
  return facets;
}

std::string BinaryStl(const std::vector<Facet>& facets) {
  std::string bytes(80, ' ');
  const std::uint32_t count = static_cast<std::uint32_t>(facets.size());
  bytes.append(reinterpret_cast<const char*>(&count), 4);
  for (const Facet& facet : facets) {
    float values[12] = {0, 0, 0};
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) values[3 + 3 * c + k] = static_cast<float>(facet[c][k]);
    }
    bytes.append(reinterpret_cast<const char*>(values), sizeof(values));
    bytes.append(2, '\0');
  }
  return bytes;
}

std::string AsciiStl(const std::vector<Facet>& facets) {
  std::string text = "solid parts\n";
  for (const Facet& facet : facets) {
    text += " facet normal 0 0 0\n  outer loop\n";
    for (const Eigen::Vector3d& v : facet) {
      text += "   vertex " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " +
              std::to_string(v.z()) + "\n";
    }
    text += "  endloop\n endfacet\n";
  }
  return text + "endsolid parts\n";
}

const char* kUnitQuadObj =
    "# a square and a triangle, in the face forms OBJ allows\n"
    "v 0 0 0\nv 0.1 0 0\nv 0.1 0.1 0\nv 0 0.1 0.05\nvt 0 0\nvn 0 0 1\n"
    "f 1/1/1 2/1/1 3/1/1 4/1/1\nf 1//1 2//1 4//1\nf -4 -3 -1\n";

std::string Urdf(const std::string& mass, const std::string& xyz) {
  return "<robot name=\"thing\"><link name=\"base_link\">"
         "<visual><origin xyz=\"" +
         xyz +
         "\" rpy=\"0 0 0\"/><geometry><mesh filename=\"x.obj\"/></geometry></visual>"
         "<collision><origin xyz=\"" +
         xyz +
         "\" rpy=\"0 0 0\"/><geometry><mesh filename=\"x.stl\"/></geometry></collision>"
         "<inertial><mass value=\"" +
         mass + "\"/></inertial></link></robot>";
}

// Writes an object folder with the given STL bytes.
void WriteObject(const fs::path& folder, const std::string& stl,
                 const std::string& urdf = Urdf("0.2", "0.01 -0.02 0.03")) {
  WriteText(folder / "textured.obj", kUnitQuadObj);
  WriteText(folder / "textured_vhacd.stl", stl);
  WriteText(folder / "object.urdf", urdf);
}

std::string LoadError(const std::string& dir) {
  try {
    LoadObjectSet(dir);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(LoadObjectSet, ReadsTheTwentyYcbObjectsWithPlausibleSizesAndMasses) {
  if (!fs::is_directory(kYcbDir)) GTEST_SKIP() << "shared YCB data not found at " << kYcbDir;
  const std::vector<ObjectType>& set = YcbSet();
  ASSERT_EQ(set.size(), 20u);
  EXPECT_EQ(set.front().name, "002_master_chef_can");
  EXPECT_EQ(set.back().name, "065-a_cups");
  for (const ObjectType& type : set) {
    SCOPED_TRACE(type.name);
    EXPECT_GE(type.collision_parts.size(), 1u);
    EXPECT_GT(type.mass_kg, 0.0);
    EXPECT_GT(type.visual.triangles.size(), 1000u);
    const Eigen::Vector3d extent = type.max_corner() - type.min_corner();
    // The YCB dice is 16 mm; everything else is 5–30 cm.
    const double lower = type.name == "062_dice" ? 0.012 : 0.05;
    EXPECT_GE(extent.maxCoeff(), lower);
    EXPECT_LE(extent.maxCoeff(), 0.30);
    // The URDF offset centres the mesh on O, and both meshes get it.
    const Eigen::Vector3d center = 0.5 * (type.max_corner() + type.min_corner());
    EXPECT_LT(center.norm(), 0.05);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
    Eigen::Vector3d hi = -lo;
    for (const TriangleMesh& part : type.collision_parts) {
      for (const Eigen::Vector3d& v : part.vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
    }
    EXPECT_LT((lo - type.min_corner()).cwiseAbs().maxCoeff(), 0.01);
    EXPECT_LT((hi - type.max_corner()).cwiseAbs().maxCoeff(), 0.01);
  }
}

TEST(LoadObjectSet, GivesClosedConvexPartsMergedFromTheVhacdHulls) {
  if (!fs::is_directory(kYcbDir)) GTEST_SKIP() << "shared YCB data not found at " << kYcbDir;
  const std::vector<ObjectType>& set = YcbSet();
  std::size_t total = 0;
  for (const ObjectType& type : set) {
    SCOPED_TRACE(type.name);
    // V-HACD wrote up to 64 hulls per object (1,248 in all).
    EXPECT_LE(type.collision_parts.size(), 64u);
    total += type.collision_parts.size();
    for (const TriangleMesh& part : type.collision_parts) {
      EXPECT_TRUE(IsWatertight(part));
      EXPECT_GT(MeshVolume(part), 0.0);
      // Convex: no vertex in front of any face plane.
      for (const Eigen::Vector3i& t : part.triangles) {
        const Eigen::Vector3d& a = part.vertices[t[0]];
        const Eigen::Vector3d n =
            (part.vertices[t[1]] - a).cross(part.vertices[t[2]] - a).normalized();
        for (const Eigen::Vector3d& v : part.vertices) ASSERT_LT(n.dot(v - a), 1e-6);
      }
    }
  }
  // Nearly convex neighbours merge (a dice, a wooden block become one part);
  // concave objects keep many.
  EXPECT_LT(total, 600u);
  for (const ObjectType& type : set) {
    if (type.name == "062_dice" || type.name == "036_wood_block") {
      EXPECT_EQ(type.collision_parts.size(), 1u) << type.name;
    }
    if (type.name == "024_bowl" || type.name == "025_mug") {
      EXPECT_GE(type.collision_parts.size(), 20u) << type.name;
    }
  }
}

TEST(LoadObjectSet, SplitsTwoSeparateCubesIntoTwoParts) {
  ScratchDir dir("two_cubes");
  std::vector<Facet> facets = CubeFacets({0, 0, 0}, 0.02);
  const std::vector<Facet> second = CubeFacets({0.05, 0, 0}, 0.03);
  facets.insert(facets.end(), second.begin(), second.end());
  WriteObject(dir.path() / "a_binary", BinaryStl(facets));
  WriteObject(dir.path() / "b_ascii", AsciiStl(facets));
  const std::vector<ObjectType> set = LoadObjectSet(dir.path().string());
  ASSERT_EQ(set.size(), 2u);
  EXPECT_EQ(set[0].name, "a_binary");
  for (const ObjectType& type : set) {
    ASSERT_EQ(type.collision_parts.size(), 2u);
    EXPECT_EQ(type.collision_parts[0].vertices.size(), 8u);
    EXPECT_NEAR(MeshVolume(type.collision_parts[0]), 0.02 * 0.02 * 0.02, 1e-9);
    EXPECT_NEAR(MeshVolume(type.collision_parts[1]), 0.03 * 0.03 * 0.03, 1e-9);
    EXPECT_DOUBLE_EQ(type.mass_kg, 0.2);
  }
}

TEST(LoadObjectSet, KeepsCubesThatShareAnEdgeApartWhenWrittenPartByPart) {
  ScratchDir dir("touching_cubes");
  // The second cube's edge lies on the first one's: shared vertex positions
  // would make them one component (sizes exact in binary).
  std::vector<Facet> facets = CubeFacets({0, 0, 0}, 0.125);
  const std::vector<Facet> second = CubeFacets({0.125, 0.125, 0}, 0.125);
  facets.insert(facets.end(), second.begin(), second.end());
  WriteObject(dir.path() / "touching", BinaryStl(facets));
  const std::vector<ObjectType> set = LoadObjectSet(dir.path().string());
  ASSERT_EQ(set.size(), 1u);
  EXPECT_EQ(set[0].collision_parts.size(), 2u);
}

TEST(LoadObjectSet, MergesPartsWhoseUnionIsConvex) {
  ScratchDir dir("face_to_face");
  // Two cubes sharing a face: their hull is exactly their union, a box.
  std::vector<Facet> facets = CubeFacets({0, 0, 0}, 0.125);
  const std::vector<Facet> second = CubeFacets({0.125, 0, 0}, 0.125);
  facets.insert(facets.end(), second.begin(), second.end());
  WriteObject(dir.path() / "slab", BinaryStl(facets));
  const std::vector<ObjectType> set = LoadObjectSet(dir.path().string());
  ASSERT_EQ(set.size(), 1u);
  ASSERT_EQ(set[0].collision_parts.size(), 1u);
  EXPECT_NEAR(MeshVolume(set[0].collision_parts[0]), 2 * std::pow(0.125, 3), 1e-9);
  EXPECT_EQ(set[0].collision_parts[0].vertices.size(), 8u);
}

TEST(LoadObjectSet, FallsBackToConnectedComponentsForInterleavedTriangles) {
  ScratchDir dir("interleaved");
  const std::vector<Facet> first = CubeFacets({0, 0, 0}, 0.02);
  const std::vector<Facet> second = CubeFacets({0.05, 0, 0}, 0.02);
  std::vector<Facet> facets;
  for (std::size_t k = 0; k < first.size(); ++k) {
    facets.push_back(first[k]);
    facets.push_back(second[k]);
  }
  WriteObject(dir.path() / "mixed", BinaryStl(facets));
  const std::vector<ObjectType> set = LoadObjectSet(dir.path().string());
  ASSERT_EQ(set.size(), 1u);
  ASSERT_EQ(set[0].collision_parts.size(), 2u);
  EXPECT_TRUE(IsWatertight(set[0].collision_parts[0]));
}

TEST(LoadObjectSet, ReadsObjFaceFormsAndAppliesTheUrdfOffset) {
  ScratchDir dir("obj");
  WriteObject(dir.path() / "thing", BinaryStl(CubeFacets({0, 0, 0}, 0.02)));
  const std::vector<ObjectType> set = LoadObjectSet(dir.path().string());
  ASSERT_EQ(set.size(), 1u);
  const TriangleMesh& visual = set[0].visual;
  ASSERT_EQ(visual.vertices.size(), 4u);
  // The quad fans into two triangles; the relative face is 1 2 4.
  ASSERT_EQ(visual.triangles.size(), 4u);
  EXPECT_EQ(visual.triangles[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(visual.triangles[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_EQ(visual.triangles[3], Eigen::Vector3i(0, 1, 3));
  EXPECT_TRUE(visual.vertices[0].isApprox(Eigen::Vector3d(0.01, -0.02, 0.03)));
  EXPECT_TRUE(set[0].min_corner().isApprox(Eigen::Vector3d(0.01, -0.02, 0.03)));
  EXPECT_TRUE(set[0].max_corner().isApprox(Eigen::Vector3d(0.11, 0.08, 0.08)));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  for (const Eigen::Vector3d& v : set[0].collision_parts[0].vertices) lo = lo.cwiseMin(v);
  EXPECT_TRUE(lo.isApprox(Eigen::Vector3d(0.01, -0.02, 0.03)));
}

TEST(LoadObjectSet, NamesTheMissingDirectory) {
  EXPECT_THAT(LoadError("/nonexistent/ycb"),
              HasSubstr("LoadObjectSet(): '/nonexistent/ycb' is not a directory"));
}

TEST(LoadObjectSet, NamesAnEmptyDirectory) {
  ScratchDir dir("empty");
  fs::create_directories(dir.path() / "not_an_object");
  EXPECT_THAT(LoadError(dir.path().string()), HasSubstr("holds no object folder"));
}

TEST(LoadObjectSet, NamesTheFolderAndTheMissingFile) {
  ScratchDir dir("missing");
  WriteObject(dir.path() / "thing", BinaryStl(CubeFacets({0, 0, 0}, 0.02)));
  fs::remove(dir.path() / "thing" / "object.urdf");
  EXPECT_THAT(LoadError(dir.path().string()),
              HasSubstr((dir.path() / "thing" / "object.urdf").string() +
                        ": is missing; an object folder needs textured.obj"));
}

TEST(LoadObjectSet, NamesTheFileAndLineOfABadObjFace) {
  ScratchDir dir("bad_obj");
  WriteObject(dir.path() / "thing", BinaryStl(CubeFacets({0, 0, 0}, 0.02)));
  WriteText(dir.path() / "thing" / "textured.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  EXPECT_THAT(LoadError(dir.path().string()),
              HasSubstr("thing/textured.obj: line 3: face index 7 is out of range (2 vertices"));
}

TEST(LoadObjectSet, RejectsAFileThatIsNoStl) {
  ScratchDir dir("bad_stl");
  WriteObject(dir.path() / "thing", "just some bytes");
  EXPECT_THAT(LoadError(dir.path().string()),
              HasSubstr("thing/textured_vhacd.stl: is neither a binary STL"));
}

TEST(LoadObjectSet, RejectsMalformedUrdfAndMissingMass) {
  ScratchDir dir("bad_urdf");
  WriteObject(dir.path() / "thing", BinaryStl(CubeFacets({0, 0, 0}, 0.02)),
              "<robot><link name=\"a\">");
  EXPECT_THAT(LoadError(dir.path().string()),
              HasSubstr("thing/object.urdf: is not well-formed XML"));
  WriteText(dir.path() / "thing" / "object.urdf", "<robot><link name=\"a\"/></robot>");
  EXPECT_THAT(LoadError(dir.path().string()), HasSubstr("has no <inertial><mass value"));
  WriteText(dir.path() / "thing" / "object.urdf", Urdf("-1", "0 0 0"));
  EXPECT_THAT(LoadError(dir.path().string()), HasSubstr("it must be positive"));
}

TEST(Primitives, AreWatertightWithTheirVolumes) {
  const double pi = kPi;
  const ObjectType box = MakeBox({0.04, 0.06, 0.10}, 0.2);
  EXPECT_TRUE(IsWatertight(box.visual));
  EXPECT_NEAR(MeshVolume(box.visual), 0.04 * 0.06 * 0.10, 1e-12);
  EXPECT_EQ(box.name, "box_40x60x100mm");
  const ObjectType cylinder = MakeCylinder(0.03, 0.1, 0.3);
  EXPECT_TRUE(IsWatertight(cylinder.visual));
  EXPECT_NEAR(MeshVolume(cylinder.visual), pi * 0.03 * 0.03 * 0.1, 0.01 * pi * 0.03 * 0.03 * 0.1);
  const ObjectType sphere = MakeSphere(0.035, 0.1);
  EXPECT_TRUE(IsWatertight(sphere.visual));
  EXPECT_NEAR(MeshVolume(sphere.visual), 4.0 / 3.0 * pi * std::pow(0.035, 3),
              0.05 * 4.0 / 3.0 * pi * std::pow(0.035, 3));
  for (const ObjectType& type : {box, cylinder, sphere}) {
    ASSERT_EQ(type.collision_parts.size(), 1u);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();  // centred on O
    for (const Eigen::Vector3d& v : type.visual.vertices) mean += v;
    EXPECT_LT(mean.norm() / type.visual.vertices.size(), 1e-12);
  }
  // The sphere rests on a flat face, not on a vertex.
  int bottom = 0;
  for (const Eigen::Vector3d& v : sphere.visual.vertices) {
    bottom += v.z() < sphere.min_corner().z() + 1e-12 ? 1 : 0;
  }
  EXPECT_EQ(bottom, 3);
  EXPECT_THAT(
      [] {
        MakeBox({0.04, -0.06, 0.1}, 0.2);
      },
      testing::ThrowsMessage<std::invalid_argument>(HasSubstr("MakeBox(): a size is -0.06")));
  EXPECT_THROW(MakeSphere(0.03, 0.0), std::invalid_argument);
}

TEST(Primitives, SetFitsTheGripperWithLightMasses) {
  const std::vector<ObjectType> set = PrimitiveObjectSet();
  ASSERT_EQ(set.size(), 5u);
  for (const ObjectType& type : set) {
    SCOPED_TRACE(type.name);
    const Eigen::Vector3d extent = type.max_corner() - type.min_corner();
    EXPECT_LE(std::min(extent.x(), extent.y()), 0.08);
    EXPECT_GE(type.mass_kg, 0.1);
    EXPECT_LE(type.mass_kg, 0.3);
  }
}

TEST(NarrowestFootprintWidth, IsTheSmallestCaliperWidthOfTheUprightFootprint) {
  // A 4 cm x 6 cm box turned by 30 degrees about z is still 4 cm across.
  ObjectType box = MakeBox({0.04, 0.06, 0.10}, 0.2);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (TriangleMesh* mesh : {&box.visual, &box.collision_parts[0]}) {
    for (Eigen::Vector3d& v : mesh->vertices) v = R * v;
  }
  EXPECT_NEAR(NarrowestFootprintWidth(box), 0.04, 1e-12);
  // A 48-sided cylinder of radius 3 cm: 2r·cos(π/48) across its flats.
  EXPECT_NEAR(NarrowestFootprintWidth(MakeCylinder(0.03, 0.1, 0.2)), 0.06 * std::cos(kPi / 48),
              1e-9);
  EXPECT_NEAR(NarrowestFootprintWidth(box.Scaled(0.5)), 0.02, 1e-12);
  EXPECT_EQ(NarrowestFootprintWidth(ObjectType{}), 0.0);
}

TEST(NarrowestFootprintWidth, SeparatesTheYcbObjectsWiderThanTheFrankaHand) {
  if (!fs::is_directory(kYcbDir)) GTEST_SKIP() << "shared YCB data not found at " << kYcbDir;
  // YCB's published sizes: the bowl is 159 mm across, the master chef can
  // 102 mm, the softball 96 mm, the large marker 18 mm, the die 16 mm.
  std::map<std::string, double> width;
  for (const ObjectType& type : YcbSet()) width[type.name] = NarrowestFootprintWidth(type);
  EXPECT_NEAR(width.at("024_bowl"), 0.159, 0.01);
  EXPECT_NEAR(width.at("002_master_chef_can"), 0.102, 0.01);
  EXPECT_NEAR(width.at("054_softball"), 0.096, 0.01);
  EXPECT_NEAR(width.at("040_large_marker"), 0.018, 0.003);
  EXPECT_NEAR(width.at("062_dice"), 0.016, 0.003);
}

TEST(ObjectType, ScaledScalesBoundsAndMassByTheCube) {
  const ObjectType box = MakeBox({0.04, 0.06, 0.10}, 0.2);
  const ObjectType half = box.Scaled(0.5);
  EXPECT_TRUE(half.max_corner().isApprox(0.5 * box.max_corner()));
  EXPECT_TRUE(
      half.collision_parts[0].vertices[7].isApprox(0.5 * box.collision_parts[0].vertices[7]));
  EXPECT_DOUBLE_EQ(half.mass_kg, 0.2 * 0.125);
  EXPECT_DOUBLE_EQ(box.scale, 1.0);
  EXPECT_DOUBLE_EQ(half.Scaled(0.8).scale, 0.4);
  EXPECT_THROW(box.Scaled(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp::sim
