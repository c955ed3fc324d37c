// SPDX-License-Identifier: BSD-3-Clause
// What every PCL shell shares (docs/DESIGN.md 8): a failure is printed once with PCL_ERROR and kept in
// getErrorMessage(), which names the class; the old names of renamed setters still forward.
#include <pcl_ppss/mls_smoothing.h>
#include <pcl_ppss/mls_surface.h>
#include <pcl_ppss/ppss_base_sampler.h>
#include <pcl_ppss/ppss_codec.h>
#include <pcl_ppss/ppss_refiner.h>

#include <pcl/console/print.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

using namespace pcl_ppss;

namespace {

/** A flat 10 x 10 grid of spacing 0.1 (enough points for every shell to start). */
pcl::PointCloud<pcl::PointXYZ>::Ptr
grid ()
{
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      cloud->push_back (pcl::PointXYZ (0.1f * static_cast<float> (i), 0.1f * static_cast<float> (j), 0.0f));
  return cloud;
}

/** Silences pcl::console while alive: the shells' PCL_ERROR lines are expected here. */
class QuietConsole
{
public:
  QuietConsole () : saved_ (pcl::console::getVerbosityLevel ())
  {
    pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
  }
  ~QuietConsole () { pcl::console::setVerbosityLevel (saved_); }

private:
  pcl::console::VERBOSITY_LEVEL saved_;
};

/** \a message is non-empty and starts with "[pcl_ppss::<class_name>::". */
::testing::AssertionResult
namesClass (const std::string& message, const std::string& class_name)
{
  if (message.rfind ("[pcl_ppss::" + class_name + "::", 0) == 0)
    return ::testing::AssertionSuccess ();
  return ::testing::AssertionFailure () << "'" << message << "' does not name " << class_name;
}

} // namespace

TEST (ShellErrors, BaseSamplerNamesItself)
{
  const QuietConsole quiet;
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (grid ());
  sampler.setMaxNormalDeviation (2.0); // out of [0, 1]
  pcl::PointCloud<pcl::PointXYZ> out;
  sampler.filter (out);
  EXPECT_TRUE (out.empty ());
  EXPECT_TRUE (namesClass (sampler.getErrorMessage (), "PPSSBaseSampler"));
  EXPECT_NE (sampler.getErrorMessage ().find ("epsilon"), std::string::npos) << sampler.getErrorMessage ();
  sampler.setMaxNormalDeviation (0.01);
  sampler.filter (out);
  EXPECT_TRUE (sampler.getErrorMessage ().empty ()) << sampler.getErrorMessage ();
}

TEST (ShellErrors, RefinerNamesItself)
{
  const QuietConsole quiet;
  PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ());
  pcl::PointCloud<pcl::PointNormal> out;
  refiner.process (out);
  EXPECT_TRUE (out.empty ());
  EXPECT_TRUE (namesClass (refiner.getErrorMessage (), "PPSSRefiner"));
}

TEST (ShellErrors, CodecNamesItself)
{
  const QuietConsole quiet;
  PPSSCodec<pcl::PointXYZ> codec;
  const std::vector<std::uint8_t> garbage (64, 0x5a);
  pcl::PointCloud<pcl::PointNormal> out;
  EXPECT_FALSE (codec.decode (garbage.data (), garbage.size (), out));
  EXPECT_TRUE (namesClass (codec.getErrorMessage (), "PPSSCodec"));
  std::vector<std::uint8_t> stream;
  EXPECT_FALSE (codec.encode (pcl::PointCloud<pcl::PointXYZ> (), stream));
  EXPECT_TRUE (namesClass (codec.getErrorMessage (), "PPSSCodec"));
}

TEST (ShellErrors, MLSSurfaceNamesItself)
{
  const QuietConsole quiet;
  MLSSurface<pcl::PointXYZ> surface;
  EXPECT_FALSE (surface.initCompute ()); // no input cloud
  EXPECT_TRUE (namesClass (surface.getErrorMessage (), "MLSSurface"));
  mls::MLSParameters params;
  params.h = 0.2;
  surface.setParameters (params);
  surface.setInputCloud (grid ());
  EXPECT_TRUE (surface.initCompute ());
  EXPECT_TRUE (surface.getErrorMessage ().empty ()) << surface.getErrorMessage ();
}

TEST (ShellErrors, MLSSmoothingNamesItself)
{
  const QuietConsole quiet;
  MLSSmoothing<pcl::PointXYZ, pcl::PointNormal> smoothing;
  smoothing.setInputCloud (pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ());
  pcl::PointCloud<pcl::PointNormal> out;
  smoothing.process (out);
  EXPECT_TRUE (namesClass (smoothing.getErrorMessage (), "MLSSmoothing"));
  smoothing.setInputCloud (grid ());
  smoothing.setPolynomialOrder (9); // out of 1..4: MLSSurface refuses it
  smoothing.process (out);
  EXPECT_TRUE (out.empty ());
  EXPECT_TRUE (namesClass (smoothing.getErrorMessage (), "MLSSmoothing"));
  EXPECT_NE (smoothing.getErrorMessage ().find ("MLSSurface"), std::string::npos) << smoothing.getErrorMessage ();
}

// The old names, kept for one release, forward to the new ones (the only calls of them in the tests).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"

TEST (RenamedInThisRelease, SamplerSetSearchRadiusForwards)
{
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setSearchRadius (0.25);
  EXPECT_EQ (sampler.getGaussianWidth (), 0.25);
}

TEST (RenamedInThisRelease, SamplerGetSearchRadiusForwards)
{
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setGaussianWidth (0.25);
  EXPECT_EQ (sampler.getSearchRadius (), 0.25);
}

TEST (RenamedInThisRelease, SamplerGetUsedSearchRadiusForwards)
{
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (grid ());
  sampler.setGaussianWidth (0.25);
  pcl::PointCloud<pcl::PointXYZ> out;
  sampler.filter (out);
  EXPECT_EQ (sampler.getUsedGaussianWidth (), 0.25);
  EXPECT_EQ (sampler.getUsedSearchRadius (), sampler.getUsedGaussianWidth ());
}

TEST (RenamedInThisRelease, CodecSetBaseSearchRadiusForwards)
{
  PPSSCodec<pcl::PointXYZ> codec;
  codec.setBaseSearchRadius (0.25);
  EXPECT_EQ (codec.getBaseGaussianWidth (), 0.25);
}

TEST (RenamedInThisRelease, CodecGetBaseSearchRadiusForwards)
{
  PPSSCodec<pcl::PointXYZ> codec;
  codec.setBaseGaussianWidth (0.25);
  EXPECT_EQ (codec.getBaseSearchRadius (), 0.25);
}

TEST (RenamedInThisRelease, DefaultBaseRadiusOverSpacingIsTheWidthConstant)
{
  EXPECT_EQ (codec::default_base_radius_over_spacing, codec::default_base_width_over_spacing);
}

#pragma GCC diagnostic pop
