// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file cloud_chunks.h
 * \brief Clouds read in chunks, for out-of-core binning (codec/tile_binning.h: ppss_tile_encode
 * -tile_size, the Python module's bin_tiles): binary PCD files and binary little-endian PLY files (x,
 * y, z of float or double, the vertex element first) that hold the records their header
 * (cloud_header.h) declares are read a chunk at a time; any other file is loaded whole (io::loadCloud,
 * which refuses a file it cannot read) and served in chunks from memory. The points are those
 * loadCloud keeps (finite), in the same order.
 */
#pragma once

#include <pcl_ppss/codec/tile_binning.h>
#include <pcl_ppss/io/pcl_ppss_io_export.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace io {

/** \brief The finite points of several files, one after the other, a chunk at a time. */
class PCL_PPSS_IO_EXPORT FileChunks : public codec::PointChunks
{
public:
  explicit FileChunks (std::vector<std::string> paths, std::size_t chunk_points = std::size_t{1} << 20);
  ~FileChunks () override;
  bool rewind (std::string& error) override;
  bool next (pcl::PointCloud<pcl::PointXYZ>& chunk, std::string& error) override;
  /** \brief Whether every file is read in chunks (else some is held in memory). */
  bool streamed () const;

  /** \brief Where the x, y, z of a file's fixed-size binary records are. */
  struct Layout
  {
    bool binary = false;
    std::size_t header_bytes = 0, record_bytes = 0, records = 0;
    std::size_t offset[3] = {0, 0, 0};
    bool is_double[3] = {false, false, false};
  };

private:
  bool open (std::size_t file, std::string& error);

  std::vector<std::string> paths_;
  std::vector<Layout> layouts_;
  std::size_t chunk_points_;
  std::size_t file_ = 0, record_ = 0;
  std::FILE* stream_ = nullptr;
  pcl::PointCloud<pcl::PointXYZ> loaded_; ///< a file that is not read in chunks
  std::size_t loaded_next_ = 0;
};

} // namespace io
} // namespace pcl_ppss
