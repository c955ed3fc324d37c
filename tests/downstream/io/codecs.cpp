// SPDX-License-Identifier: BSD-3-Clause
// A pipeline stage written for PCL's octree codec, compiled in a downstream project against an
// installed pcl_ppss: the same template function instantiated with
// pcl::io::OctreePointCloudCompression and with pcl_ppss::PPSSCodec round-trips a sphere through
// each (README, "switches by the type alone"). Exit status 0 when both decode points near the input.
#include <pcl_ppss/ppss_codec.h>

#include <pcl/compression/octree_pointcloud_compression.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <sstream>

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

/** The stage as written for the octree codec: only Codec's type differs between the two uses. */
template <typename Codec>
Cloud::Ptr
throughCodec (Codec& encoder, Codec& decoder, const Cloud::ConstPtr& cloud)
{
  std::stringstream compressed;
  encoder.encodePointCloud (cloud, compressed);
  Cloud::Ptr decoded (new Cloud);
  decoder.decodePointCloud (compressed, decoded);
  return decoded;
}

/** 20,000 Fibonacci points on the unit sphere. */
Cloud::Ptr
sphere ()
{
  Cloud::Ptr cloud (new Cloud);
  const int n = 20000;
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt (5.0));
  for (int i = 0; i < n; ++i)
  {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt (1.0 - z * z);
    cloud->push_back (pcl::PointXYZ (static_cast<float> (r * std::cos (golden * i)),
                                     static_cast<float> (r * std::sin (golden * i)), static_cast<float> (z)));
  }
  return cloud;
}

/** Whether \a decoded holds at least \a least points, each within \a tolerance of the unit sphere. */
bool
check (const char* codec, const Cloud& decoded, std::size_t least, double tolerance)
{
  double worst = 0.0;
  for (const auto& p : decoded)
    worst = std::max (worst, std::abs (static_cast<double> (p.getVector3fMap ().norm ()) - 1.0));
  const bool ok = decoded.size () >= least && worst <= tolerance;
  std::printf ("  %-28s %zu points, farthest %.2e from the sphere (limit %.1e) %s\n", codec, decoded.size (), worst,
               tolerance, ok ? "ok" : "FAILED");
  return ok;
}

} // namespace

int
main ()
{
  const Cloud::ConstPtr input = sphere ();
  pcl::io::OctreePointCloudCompression<pcl::PointXYZ> octree_encoder (
    pcl::io::MED_RES_OFFLINE_COMPRESSION_WITHOUT_COLOR, false),
    octree_decoder (pcl::io::MED_RES_OFFLINE_COMPRESSION_WITHOUT_COLOR, false);
  pcl_ppss::PPSSCodec<pcl::PointXYZ> ppss_encoder, ppss_decoder;
  ppss_encoder.setErrorBound (1e-3);
  std::printf ("one template function, two codecs\n");
  // The octree's medium profile keeps points within about 5 mm; PPSS's bound 1e-3 D is 3.5 mm, and its
  // surface (an MLS fit of the sphere) adds well under that.
  const bool octree_ok = check ("OctreePointCloudCompression", *throughCodec (octree_encoder, octree_decoder, input),
                                input->size () / 2, 1e-2);
  const bool ppss_ok = check ("PPSSCodec", *throughCodec (ppss_encoder, ppss_decoder, input), input->size () / 2, 1e-2);
  return octree_ok && ppss_ok ? 0 : 1;
}
