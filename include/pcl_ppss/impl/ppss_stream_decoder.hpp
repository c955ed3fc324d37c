// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl_ppss/ppss_codec.h>
#include <pcl_ppss/ppss_stream_decoder.h>

#include <pcl/console/print.h>

template <typename PointT>
bool
pcl_ppss::PPSSStreamDecoder<PointT>::append (const std::uint8_t* data, std::size_t size)
{
  if (!decoder_)
  {
    error_.clear ();
    decoder_ = std::make_unique<codec::IncrementalDecoder> (options_);
    decoder_->setLevelCallback ([this] (int level) {
      if (!callback_)
        return;
      PointCloud cloud;
      hierarchyToCloud (decoder_->hierarchy (), cloud);
      callback_ (level, cloud);
    });
  }
  if (decoder_->append (data, size))
    return true;
  if (error_.empty ())
  {
    PCL_ERROR ("[pcl_ppss::%s::append] %s.\n", getClassName ().c_str (), decoder_->error ().c_str ());
    error_ = "[pcl_ppss::" + getClassName () + "::append] " + decoder_->error ();
  }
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
  if (ready == 0 || level >= ready)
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
