// SPDX-License-Identifier: BSD-3-Clause
// The guarded reader (io/cloud_header.h, io/cloud_reader.h, io/cloud_fields.h): headers that promise
// more than the file holds, points without x, y or z, PLY types PLY does not define and PCD files
// without a DATA line are refused before PCL reads them, with one message naming the file; what
// passes reads as PCL reads it, any coordinate type converted; PLY meshes likewise.
#include "io_fixtures.h"

#include <pcl_ppss/io/cloud_fields.h>
#include <pcl_ppss/io/cloud_header.h>
#include <pcl_ppss/io/cloud_reader.h>

#include <pcl/io/pcd_io.h>

#include <gtest/gtest.h>

#include <sstream>

using namespace pcl_ppss;
using pcl_ppss::test::bytesOf;
using pcl_ppss::test::pcdHeader;
using pcl_ppss::test::plyHeader;
using pcl_ppss::test::waveCoordinates;

namespace {

using IoReader = pcl_ppss::test::IoFiles;
const std::string xyz_properties = "property float x\nproperty float y\nproperty float z\n";

/** readCloudFile's error for \a path ("" when it reads). */
std::string
readError (const std::string& path)
{
  pcl::PCLPointCloud2 blob;
  std::string error;
  return io::readCloudFile (path, blob, error) ? "" : error;
}

bool
contains (const std::string& text, const std::string& part)
{
  return text.find (part) != std::string::npos;
}

TEST (IoCloudHeader, PcdFieldLayout)
{
  std::istringstream in ("VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 8 4\nTYPE F F F U\nCOUNT 1 1 1 2\nWIDTH 3\n"
                         "HEIGHT 2\nPOINTS 6\nDATA binary\nrest");
  io::CloudHeader header;
  std::string error;
  ASSERT_TRUE (io::readCloudHeader (in, false, header, error)) << error;
  ASSERT_EQ (header.elements.size (), 1u);
  const io::CloudElement& points = header.elements[0];
  EXPECT_EQ (points.records, 6u);
  EXPECT_EQ (points.record_bytes, 4u + 4u + 8u + 2 * 4u);
  ASSERT_EQ (points.fields.size (), 4u);
  EXPECT_EQ (points.fields[2].offset, 8u);
  EXPECT_EQ (points.fields[3].offset, 16u);
  EXPECT_EQ (points.fields[3].type, 'U');
  EXPECT_EQ (points.fields[3].count, 2u);
  EXPECT_EQ (header.data, io::CloudData::binary);
  EXPECT_TRUE (header.consistent);
  std::string rest;
  in >> rest;
  EXPECT_EQ (rest, "rest") << "the stream is left after the header";
}

TEST (IoCloudHeader, UnknownPlyTypesAreAnError)
{
  for (const std::string property : {"property float128 x\n", "property list uchar quux vertex_indices\n",
                                     "property list float32x uint vertex_indices\n"})
  {
    std::istringstream in ("ply\nformat binary_little_endian 1.0\nelement vertex 4\n" + property + "end_header\n");
    io::CloudHeader header;
    std::string error;
    EXPECT_FALSE (io::readCloudHeader (in, true, header, error)) << property;
    EXPECT_TRUE (contains (error, "unknown type")) << error;
  }
  std::istringstream known ("ply\nformat ascii 1.0\nelement vertex 4\nproperty uint8 a\nproperty int16 b\n"
                            "property float64 c\nproperty list uchar int d\nend_header\n");
  io::CloudHeader header;
  std::string error;
  ASSERT_TRUE (io::readCloudHeader (known, true, header, error)) << error;
  EXPECT_EQ (header.elements[0].record_bytes, 1u + 2u + 8u + 1u);
  EXPECT_TRUE (header.elements[0].hasList ());
}

TEST_F (IoReader, HeadersThatPromiseMoreThanTheFileHoldsAreRefused)
{
  const auto ten = bytesOf (waveCoordinates<float> (10));
  const std::string cases[] = {
    write ("binary.pcd", pcdHeader ("x y z", 3, 1000), ten),
    write ("ascii.pcd", pcdHeader ("x y z", 3, 1000, "ascii") + "0 0 0\n1 1 1\n"),
    write ("binary.ply", plyHeader (1000, xyz_properties), ten),
  };
  for (const auto& path : cases)
  {
    std::string error;
    EXPECT_FALSE (io::checkDeclaredSize (path, error)) << path;
    EXPECT_TRUE (contains (error, path + ": the header declares 1000 points")) << error;
    EXPECT_EQ (readError (path), error);
    pcl::PointCloud<pcl::PointXYZ> cloud;
    std::size_t non_finite = 0;
    EXPECT_FALSE (io::loadCloud (path, cloud, non_finite, error));
  }
  // The same headers with what they promise read.
  const auto all = bytesOf (waveCoordinates<float> (1000));
  EXPECT_EQ (readError (write ("full.pcd", pcdHeader ("x y z", 3, 1000), all)), "");
  EXPECT_EQ (readError (write ("full.ply", plyHeader (1000, xyz_properties), all)), "");
}

TEST_F (IoReader, PointsWithoutXyzAreRefused)
{
  const auto xy = bytesOf (std::vector<float> (200, 0.5f));
  const std::string pcd = write ("xy.pcd", pcdHeader ("x y", 2, 100), xy);
  EXPECT_EQ (readError (pcd), pcd + ": the points have no z coordinate (fields: x y)");
  const std::string ply = write ("xy.ply", plyHeader (100, "property float x\nproperty float y\n"), xy);
  EXPECT_EQ (readError (ply), ply + ": the points have no z coordinate (fields: x y)");
  const std::string abc = write ("abc.pcd", pcdHeader ("a b c", 3, 100), bytesOf (std::vector<float> (300)));
  EXPECT_EQ (readError (abc), abc + ": the points have no x coordinate (fields: a b c)");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::size_t non_finite = 0;
  std::string error;
  EXPECT_FALSE (io::loadCloud (pcd, cloud, non_finite, error)) << "no silent zeros for z";
  EXPECT_TRUE (cloud.empty ());
}

TEST_F (IoReader, FilesPclCannotReadSafelyAreRefusedFirst)
{
  const std::string unknown = write ("unknown.ply", plyHeader (10, "property float128 x\n" + xyz_properties));
  EXPECT_TRUE (contains (readError (unknown), "not a readable ply file (the header has a property of unknown type"));
  const std::string no_data = write ("no_data.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n");
  EXPECT_TRUE (contains (readError (no_data), "no DATA line")) << readError (no_data);
  const std::string odd = write ("odd.pcd", pcdHeader ("x y z", 3, 1, "foo"), bytesOf (waveCoordinates<float> (1)));
  EXPECT_EQ (readError (odd), odd + ": not a readable pcd file (no PCD header)");
  const std::string text = write ("text.pcd", "hello\nworld\n");
  EXPECT_FALSE (readError (text).empty ());
  EXPECT_EQ (readError (write ("cloud.xyz", "0 0 0\n")), path ("cloud.xyz") + ": unsupported file type (expected .pcd "
                                                                              "or .ply)");
  EXPECT_EQ (readError (directory_ + "/missing.pcd"),
             directory_ + "/missing.pcd: cannot open the file (No such file or directory)");
  EXPECT_EQ (readError (directory_), directory_ + ": unsupported file type (expected .pcd or .ply)");
  std::string error;
  EXPECT_FALSE (io::checkInputFile (directory_, error));
  EXPECT_EQ (error, directory_ + ": is a directory; give the path of a file");
  const std::string empty = write ("empty.pcd", pcdHeader ("x y z", 3, 0));
  EXPECT_EQ (readError (empty), empty + ": the cloud is empty (0 points)");
}

TEST_F (IoReader, CoordinatesOfAnyTypeFiniteAndInRange)
{
  const std::string path =
    write ("double.pcd", pcdHeader ("x y z", 3, 50, "binary", 8), bytesOf (waveCoordinates<double> (50, 7)));
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::size_t non_finite = 0;
  std::string error;
  pcl::PCLPointCloud2 blob;
  std::vector<std::uint32_t> pixels;
  ASSERT_TRUE (io::loadCloud (path, cloud, non_finite, error, &blob, &pixels)) << error;
  EXPECT_EQ (non_finite, 7u);
  ASSERT_EQ (cloud.size (), 43u);
  ASSERT_EQ (pixels.size (), 43u);
  const auto expected = waveCoordinates<double> (50, 7);
  for (std::size_t k = 0; k < cloud.size (); ++k)
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ (cloud[k].data[a], static_cast<float> (expected[3 * pixels[k] + a]));
  EXPECT_EQ (blob.width, 50u);
  EXPECT_EQ (io::fieldValue (blob, *io::findField (blob, "y"), 3), expected[3 * 3 + 1]);
  EXPECT_EQ (cloud.width, 43u);
  EXPECT_EQ (cloud.height, 1u);

  const std::string nan =
    write ("nan.pcd", pcdHeader ("x y z", 3, 5), bytesOf (std::vector<float> (15, std::nanf (""))));
  EXPECT_FALSE (io::loadCloud (nan, cloud, non_finite, error));
  EXPECT_EQ (error, nan + ": the cloud has no finite points (5 non-finite)");
  auto far = waveCoordinates<float> (5);
  far[4] = 2e15f;
  EXPECT_FALSE (io::loadCloud (write ("far.pcd", pcdHeader ("x y z", 3, 5), bytesOf (far)), cloud, non_finite, error));
  EXPECT_TRUE (contains (error, "beyond the tools' limit 1e+15")) << error;
}

TEST_F (IoReader, PlyMeshes)
{
  const std::string faces = "element face 2\nproperty list uchar int vertex_indices\n";
  const std::string header = "ply\nformat ascii 1.0\nelement vertex 4\n" + xyz_properties + faces + "end_header\n";
  const std::string square = write ("square.ply", header + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
  pcl::PolygonMesh mesh;
  std::string error;
  ASSERT_TRUE (io::readPlyMesh (square, mesh, error)) << error;
  EXPECT_EQ (mesh.polygons.size (), 2u);
  EXPECT_EQ (mesh.cloud.width * mesh.cloud.height, 4u);
  // Two faces promised, none held; and a file PCL does not read as a mesh.
  EXPECT_FALSE (io::readPlyMesh (write ("cut.ply", header + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n"), mesh, error));
  EXPECT_TRUE (contains (error, "cut.ply: the header declares 6 points")) << error;
  std::string odd_format = header;
  odd_format.replace (odd_format.find ("ascii"), 5, "binary_middle_endian");
  const std::string broken = write ("broken.ply", odd_format, std::vector<std::uint8_t> (4 * 12 + 2 * 13));
  EXPECT_FALSE (io::readPlyMesh (broken, mesh, error));
  EXPECT_EQ (error, broken + ": not a readable triangle mesh (a PLY file with vertices and faces)");
}

TEST (IoCloudFields, ValuesOfEveryTypeAndTheFieldList)
{
  pcl::PointCloud<pcl::PointXYZRGBNormal> cloud;
  cloud.resize (2);
  cloud[1].x = 1.5f, cloud[1].r = 200, cloud[1].normal_y = -0.25f;
  pcl::PCLPointCloud2 blob;
  pcl::toPCLPointCloud2 (cloud, blob);
  EXPECT_EQ (io::fieldValue (blob, *io::findField (blob, "x"), 1), 1.5);
  EXPECT_EQ (io::fieldValue (blob, *io::findField (blob, "normal_y"), 1), -0.25);
  EXPECT_EQ (io::findField (blob, "intensity"), nullptr);
  EXPECT_EQ (io::fieldList (blob), "x y z rgb normal_x normal_y normal_z curvature");
  pcl::PCLPointField unknown = *io::findField (blob, "x");
  unknown.datatype = 0;
  EXPECT_TRUE (std::isnan (io::fieldValue (blob, unknown, 0)));
  EXPECT_EQ (io::fieldList (pcl::PCLPointCloud2 ()), "none");
  EXPECT_EQ (io::extensionOf ("/a.b/c.PLY"), ".ply");
  EXPECT_EQ (io::extensionOf ("/a.b/c"), "");
}

} // namespace
