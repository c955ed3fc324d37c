// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl_ppss/ppss_codec.h>
#include <pcl_ppss/ppss_stream_decoder.h>

#include <pcl/console/print.h>
#include <pcl/type_traits.h>

template <typename PointT>
std::string
pcl_ppss::PPSSStreamDecoder<PointT>::refusedAttributes () const
{
  if (!decoder_ || !decoder_->headerReady ())
    return {};
  const auto kind = static_cast<codec::AttributeKind> (decoder_->header ().attributeFlags ());
  if ((kind == codec::AttributeKind::Color && pcl::traits::has_color_v<PointT>) ||
      (kind == codec::AttributeKind::Intensity && pcl::traits::has_intensity_v<PointT>))
    return std::string ("the stream holds ") + (kind == codec::AttributeKind::Color ? "colour" : "intensity") +
           ", which the incremental decoder does not decode: decode the whole stream with PPSSCodec, or take a "
           "point type without the field";
  return {};
}

template <typename PointT>
bool
pcl_ppss::PPSSStreamDecoder<PointT>::append (const std::uint8_t* data, std::size_t size)
{
  if (!decoder_)
  {
    error_.clear ();
    decoder_ = std::make_unique<codec::IncrementalDecoder> (options_);
    decoder_->setLevelCallback ([this] (int level) {
      if (!callback_ || !refusedAttributes ().empty ()) // never a cloud without the field's values
        return;
      PointCloud cloud;
      hierarchyToCloud (decoder_->hierarchy (), cloud);
      callback_ (level, cloud);
    });
  }
  if (!error_.empty ())
    return false;
  std::string why = refusedAttributes ();
  if (why.empty () && decoder_->append (data, size) && (why = refusedAttributes ()).empty ())
    return true;
  if (why.empty ())
    why = decoder_->error ();
  PCL_ERROR ("[pcl_ppss::%s::append] %s.\n", getClassName ().c_str (), why.c_str ());
  error_ = "[pcl_ppss::" + getClassName () + "::append] " + why;
  return false;
}

template <typename PointT>
void
pcl_ppss::PPSSStreamDecoder<PointT>::reset ()
{
  decoder_.reset ();
  error_.clear ();
}

template <typename PointT>
bool
pcl_ppss::PPSSStreamDecoder<PointT>::getCloud (PointCloud& out, int level)
{
  out.clear ();
  const int ready = levelsReady ();
  if (ready == 0 || level >= ready || !error_.empty ())
    return false;
  const refine::Hierarchy& hierarchy = decoder_->hierarchy ();
  if (hierarchy.points.empty ())
    return false;
  hierarchyToCloud (hierarchy, out, level < 0 ? hierarchy.points.size () : hierarchy.prefixSize (level));
  return true;
}

template <typename PointT>
const pcl_ppss::refine::Hierarchy&
pcl_ppss::PPSSStreamDecoder<PointT>::getHierarchy ()
{
  static const refine::Hierarchy empty;
  return decoder_ ? decoder_->hierarchy () : empty;
}

template <typename PointT>
const pcl_ppss::codec::CodecStatistics&
pcl_ppss::PPSSStreamDecoder<PointT>::getStatistics () const
{
  static const codec::CodecStatistics empty;
  return decoder_ ? decoder_->statistics () : empty;
}
