// SPDX-License-Identifier: BSD-3-Clause
// The chunked reader (io/cloud_chunks.h) gives the points a whole read gives, in the same order,
// whatever the chunk size, the file kind and the coordinate type; the attribute writer
// (io/point_attributes.h) writes rows that read back as written (colour channels rounded and clamped),
// through a file too; the container header (io/container_header.h) is the box, diagonal and count of
// the cloud, in memory and binned out of core alike.
#include "io_fixtures.h"

#include <pcl_ppss/codec/tile_binning.h>
#include <pcl_ppss/io/cloud_chunks.h>
#include <pcl_ppss/io/cloud_reader.h>
#include <pcl_ppss/io/container_header.h>
#include <pcl_ppss/io/point_attributes.h>

#include <pcl/common/common.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <gtest/gtest.h>

#include <cstring>

using namespace pcl_ppss;
using pcl_ppss::test::bytesOf;
using pcl_ppss::test::pcdHeader;
using pcl_ppss::test::plyHeader;
using pcl_ppss::test::waveCoordinates;

namespace {

using IoChunks = pcl_ppss::test::IoFiles;

/** Every chunk of \a chunks (after a rewind), one after the other; a failure fails the test. */
pcl::PointCloud<pcl::PointXYZ>
allChunks (io::FileChunks& chunks, std::size_t chunk_points)
{
  pcl::PointCloud<pcl::PointXYZ> all, chunk;
  std::string error;
  EXPECT_TRUE (chunks.rewind (error)) << error;
  while (chunks.next (chunk, error))
  {
    EXPECT_LE (chunk.size (), chunk_points);
    all += chunk;
  }
  EXPECT_EQ (error, "");
  return all;
}

/** io::loadCloud of every path, one after the other. */
pcl::PointCloud<pcl::PointXYZ>
wholeReads (const std::vector<std::string>& paths)
{
  pcl::PointCloud<pcl::PointXYZ> all, part;
  for (const auto& path : paths)
  {
    std::size_t non_finite = 0;
    std::string error;
    EXPECT_TRUE (io::loadCloud (path, part, non_finite, error)) << error;
    all += part;
  }
  return all;
}

void
expectSamePoints (const pcl::PointCloud<pcl::PointXYZ>& a, const pcl::PointCloud<pcl::PointXYZ>& b)
{
  ASSERT_EQ (a.size (), b.size ());
  for (std::size_t i = 0; i < a.size (); ++i)
    ASSERT_EQ (std::memcmp (a[i].data, b[i].data, 3 * sizeof (float)), 0) << "point " << i;
}

TEST_F (IoChunks, ChunksGiveTheWholeReadsPoints)
{
  // Binary PCD with an extra field, NaNs, double coordinates; binary PLY; an ascii PCD (read whole).
  std::vector<float> records;
  const auto xyz = waveCoordinates<float> (1000, 13);
  for (std::size_t i = 0; i < 1000; ++i)
    records.insert (records.end (), {float (i), xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]});
  const std::string binary = write ("a.pcd", pcdHeader ("t x y z", 4, 1000), bytesOf (records));
  const std::string doubles =
    write ("b.pcd", pcdHeader ("x y z", 3, 333, "binary", 8), bytesOf (waveCoordinates<double> (333, 5)));
  const std::string ply = write ("c.ply", plyHeader (500, "property float x\nproperty float y\nproperty float z\n"),
                                 bytesOf (waveCoordinates<float> (500)));
  std::string ascii_body;
  const auto ascii_xyz = waveCoordinates<float> (40);
  for (std::size_t k = 0; k < ascii_xyz.size (); ++k)
    ascii_body += std::to_string (ascii_xyz[k]) + (k % 3 == 2 ? "\n" : " ");
  const std::string ascii = write ("d.pcd", pcdHeader ("x y z", 3, 40, "ascii") + ascii_body);

  const std::vector<std::string> streamed_paths = {binary, doubles, ply};
  for (const std::size_t chunk_points : {std::size_t{1}, std::size_t{7}, std::size_t{1} << 20})
  {
    io::FileChunks chunks (streamed_paths, chunk_points);
    EXPECT_TRUE (chunks.streamed ());
    const auto whole = wholeReads (streamed_paths);
    expectSamePoints (allChunks (chunks, chunk_points), whole);
    expectSamePoints (allChunks (chunks, chunk_points), whole); // again, after a rewind
  }
  const std::vector<std::string> mixed = {ascii, binary};
  io::FileChunks chunks (mixed, 9);
  EXPECT_FALSE (chunks.streamed ()) << "an ascii file is read whole";
  expectSamePoints (allChunks (chunks, 9), wholeReads (mixed));
}

TEST_F (IoChunks, ChunksOfAFileThatBreaksItsPromiseFail)
{
  // The header is consistent but a file read whole is refused with the reader's message.
  const std::string cut = write ("cut.pcd", pcdHeader ("x y z", 3, 100), bytesOf (waveCoordinates<float> (10)));
  io::FileChunks chunks ({cut}, 8);
  EXPECT_FALSE (chunks.streamed ());
  std::string error;
  EXPECT_FALSE (chunks.rewind (error));
  EXPECT_NE (error.find (cut + ": the header declares 100 points"), std::string::npos) << error;
  auto far = waveCoordinates<float> (10);
  far[5] = -3e15f;
  io::FileChunks beyond ({write ("far.pcd", pcdHeader ("x y z", 3, 10), bytesOf (far))}, 4);
  pcl::PointCloud<pcl::PointXYZ> chunk;
  ASSERT_TRUE (beyond.rewind (error)) << error;
  EXPECT_FALSE (beyond.next (chunk, error));
  EXPECT_NE (error.find ("beyond the tools' range"), std::string::npos) << error;
}

TEST (IoPointAttributes, ColorChannelsRoundAndClamp)
{
  EXPECT_EQ (io::colorChannel (-3.0f), 0);
  EXPECT_EQ (io::colorChannel (0.49f), 0);
  EXPECT_EQ (io::colorChannel (127.5f), 128);
  EXPECT_EQ (io::colorChannel (254.6f), 255);
  EXPECT_EQ (io::colorChannel (1e9f), 255);
  const float rgb[3] = {255.0f, 16.4f, 1.0f};
  EXPECT_EQ (io::packedColor (rgb), 0x00ff1001u);
}

TEST_F (IoChunks, AttributeWriterRoundTrip)
{
  pcl::PointCloud<pcl::PointXYZ> xyz;
  refine::AttributeTable colors, intensities;
  colors.channels = 3, intensities.channels = 1;
  for (int i = 0; i < 12; ++i)
  {
    xyz.push_back (pcl::PointXYZ (0.1f * i, 0.2f, -0.3f * i));
    colors.values.insert (colors.values.end (), {21.0f * i, 255.0f - 20.0f * i, i % 2 ? 300.0f : -5.0f});
    intensities.values.push_back (0.5f * i);
  }
  xyz.width = 4, xyz.height = 3; // organized: kept so
  const auto rgba = io::withAttributes<pcl::PointXYZRGBA> (xyz, colors);
  const auto gray = io::withAttributes<pcl::PointXYZI> (xyz, intensities);
  EXPECT_EQ (rgba.width, 4u);
  EXPECT_EQ (rgba.height, 3u);
  for (std::size_t i = 0; i < xyz.size (); ++i)
  {
    EXPECT_EQ (rgba[i].getVector3fMap (), xyz[i].getVector3fMap ());
    EXPECT_EQ (rgba[i].r, io::colorChannel (colors.row (i)[0]));
    EXPECT_EQ (rgba[i].g, io::colorChannel (colors.row (i)[1]));
    EXPECT_EQ (rgba[i].b, i % 2 ? 255 : 0);
    EXPECT_EQ (rgba[i].a, 255) << "alpha: PCL's default";
    float read[3];
    detail::readAttributes (rgba[i], read);
    EXPECT_EQ (read[0], colors.row (i)[0]) << "whole channels read back as written";
    EXPECT_EQ (gray[i].intensity, intensities.row (i)[0]);
  }
  // Through a file and the guarded reader: the packed colour as written.
  const std::string path = directory_ + "/colors.pcd";
  ASSERT_EQ (pcl::io::savePCDFileBinary (path, rgba), 0);
  pcl::PointCloud<pcl::PointXYZ> loaded;
  pcl::PCLPointCloud2 blob;
  std::size_t non_finite = 0;
  std::string error;
  ASSERT_TRUE (io::loadCloud (path, loaded, non_finite, error, &blob)) << error;
  const pcl::PCLPointField* field = &blob.fields[static_cast<std::size_t> (pcl::getFieldIndex (blob, "rgba"))];
  for (std::size_t i = 0; i < xyz.size (); ++i)
  {
    std::uint32_t packed = 0;
    std::memcpy (&packed, blob.data.data () + i * blob.point_step + field->offset, 4);
    EXPECT_EQ (packed & 0xffffffu, io::packedColor (colors.row (i)));
  }
}

TEST_F (IoChunks, ContainerHeaderInMemoryAndBinnedAgree)
{
  const auto xyz = waveCoordinates<float> (3000, 11);
  const std::string path = write ("cloud.pcd", pcdHeader ("x y z", 3, 3000), bytesOf (xyz));
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::size_t non_finite = 0;
  std::string error;
  ASSERT_TRUE (io::loadCloud (path, cloud, non_finite, error)) << error;
  const codec::ContainerIndex header = io::containerHeader (cloud, 1e-4, 0.05);
  pcl::PointXYZ lo, hi;
  pcl::getMinMax3D (cloud, lo, hi);
  EXPECT_EQ (header.box_min, lo.getVector3fMap ().cast<double> ());
  EXPECT_EQ (header.box_max, hi.getVector3fMap ().cast<double> ());
  EXPECT_EQ (header.diagonal, (header.box_max - header.box_min).norm ());
  EXPECT_EQ (header.input_points, cloud.size ());
  EXPECT_EQ (header.error_bound, 1e-4);
  EXPECT_EQ (header.halo, 0.05);

  io::FileChunks chunks ({path}, 256);
  codec::BinnedTiles binned;
  ASSERT_TRUE (codec::binTiles (chunks, 0.4, 0.05, directory_, binned, error)) << error;
  const codec::ContainerIndex out_of_core = io::containerHeader (binned, 1e-4);
  codec::removeTileFiles (binned);
  EXPECT_EQ (out_of_core.box_min, header.box_min);
  EXPECT_EQ (out_of_core.box_max, header.box_max);
  EXPECT_EQ (out_of_core.diagonal, header.diagonal);
  EXPECT_EQ (out_of_core.input_points, header.input_points);
  EXPECT_EQ (out_of_core.halo, binned.plan.halo);
  EXPECT_EQ (out_of_core.error_bound, 1e-4);
}

} // namespace
