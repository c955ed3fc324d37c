// SPDX-License-Identifier: BSD-3-Clause
// PPSSCodec takes pcl::io::OctreePointCloudCompression's calls: one template function, written for the
// octree codec, compiles and round-trips with both.
#include <pcl_ppss/ppss_codec.h>

#include "test_data.h"

#include <pcl/compression/octree_pointcloud_compression.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

/** A pipeline stage as written for pcl::io::OctreePointCloudCompression: encode into a stream, decode
 * from it. Only the codec's type changes between the two instantiations. */
template <typename Codec>
Cloud::Ptr
throughCodec (Codec& encoder, Codec& decoder, const Cloud::ConstPtr& cloud)
{
  std::stringstream compressed;
  encoder.encodePointCloud (cloud, compressed);
  Cloud::Ptr decoded (new Cloud); // the octree codec writes into the cloud it is given
  decoder.decodePointCloud (compressed, decoded);
  return decoded;
}

/** The largest distance from a point of \a decoded to its nearest point of \a input. */
double
farthestFromInput (const Cloud& decoded, const Cloud::ConstPtr& input)
{
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (input);
  pcl::Indices index (1);
  std::vector<float> d2 (1);
  double worst = 0.0;
  for (const auto& p : decoded)
  {
    tree.nearestKSearch (p, 1, index, d2);
    worst = std::max (worst, std::sqrt (static_cast<double> (d2[0])));
  }
  return worst;
}

} // namespace

TEST (PclCodecInterface, OneTemplateFunctionRunsTheOctreeCodecAndPPSSCodec)
{
  const Cloud::ConstPtr bunny = pcl_ppss::test::loadCloud<pcl::PointXYZ> ("bunny.pcd");
  ASSERT_TRUE (bunny && bunny->size () > 30000);

  pcl::io::OctreePointCloudCompression<pcl::PointXYZ> octree_encoder (
    pcl::io::MED_RES_OFFLINE_COMPRESSION_WITHOUT_COLOR, false),
    octree_decoder (pcl::io::MED_RES_OFFLINE_COMPRESSION_WITHOUT_COLOR, false);
  const Cloud::Ptr by_octree = throughCodec (octree_encoder, octree_decoder, bunny);
  ASSERT_TRUE (by_octree);
  EXPECT_GT (by_octree->size (), 1000u); // the anchor works through the same function

  pcl_ppss::PPSSCodec<pcl::PointXYZ> ppss_encoder, ppss_decoder;
  const Cloud::Ptr by_ppss = throughCodec (ppss_encoder, ppss_decoder, bunny);
  ASSERT_TRUE (by_ppss);
  EXPECT_GT (by_ppss->size (), bunny->size () * 8 / 10);
  EXPECT_LT (by_ppss->size (), bunny->size () * 12 / 10);
  // The decoded surface lies on the scan: within a few of its spacings everywhere.
  EXPECT_LT (farthestFromInput (*by_ppss, bunny), 0.01);
  // The same points as decode() of the same stream.
  std::stringstream stream;
  ASSERT_TRUE (ppss_encoder.encodePointCloud (bunny, stream));
  Cloud direct;
  ASSERT_TRUE (ppss_decoder.decode (stream, direct));
  ASSERT_EQ (direct.size (), by_ppss->size ());
  for (std::size_t i = 0; i < direct.size (); ++i)
    ASSERT_EQ (direct[i].getVector3fMap (), (*by_ppss)[i].getVector3fMap ()) << i;
}

TEST (PclCodecInterface, ANullCloudOrAnEmptyStreamIsRefusedWithAMessage)
{
  pcl_ppss::PPSSCodec<pcl::PointXYZ> codec;
  std::stringstream out;
  EXPECT_FALSE (codec.encodePointCloud (Cloud::ConstPtr (), out));
  EXPECT_NE (codec.getErrorMessage ().find ("null"), std::string::npos) << codec.getErrorMessage ();
  EXPECT_TRUE (out.str ().empty ());
  std::stringstream empty;
  Cloud::Ptr decoded (new Cloud);
  decoded->push_back (pcl::PointXYZ (1.0f, 2.0f, 3.0f));
  EXPECT_FALSE (codec.decodePointCloud (empty, decoded));
  EXPECT_FALSE (codec.getErrorMessage ().empty ());
  // A null pointer is given a cloud (the octree codec would dereference it).
  std::stringstream stream;
  ASSERT_TRUE (codec.encodePointCloud (pcl_ppss::test::loadCloud<pcl::PointXYZ> ("fandisk.pcd"), stream));
  Cloud::Ptr allocated;
  ASSERT_TRUE (codec.decodePointCloud (stream, allocated));
  ASSERT_TRUE (allocated);
  EXPECT_GT (allocated->size (), 1000u);
}
