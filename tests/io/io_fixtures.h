// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file io_fixtures.h
 * \brief Files for the io layer's tests, written byte by byte (so that a header may promise what the
 * data does not hold) into a temporary directory removed with the fixture.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace test {

/** \brief A temporary directory for the files of one test. */
class IoFiles : public ::testing::Test
{
protected:
  void SetUp () override
  {
    char pattern[] = "/tmp/pcl_ppss_io_test.XXXXXX";
    ASSERT_NE (mkdtemp (pattern), nullptr);
    directory_ = pattern;
  }

  void TearDown () override
  {
    if (!directory_.empty ())
      std::filesystem::remove_all (directory_);
  }

  /** \brief Writes \a header, then \a body, to NAME in the directory; its path. */
  std::string write (const std::string& name, const std::string& header,
                     const std::vector<std::uint8_t>& body = {}) const
  {
    const std::string path = directory_ + "/" + name;
    std::ofstream out (path, std::ios::binary);
    out << header;
    out.write (reinterpret_cast<const char*> (body.data ()), static_cast<std::streamsize> (body.size ()));
    return path;
  }

  std::string path (const std::string& name) const { return directory_ + "/" + name; }

  std::string directory_;
};

/** \brief A PCD header of float fields \a fields (e.g. "x y z"), each of \a size bytes, and \a points points. */
inline std::string
pcdHeader (const std::string& fields, int count, std::size_t points, const std::string& data = "binary", int size = 4)
{
  std::string sizes, types, counts;
  for (int f = 0; f < count; ++f)
    sizes += " " + std::to_string (size), types += " F", counts += " 1";
  return "VERSION 0.7\nFIELDS " + fields + "\nSIZE" + sizes + "\nTYPE" + types + "\nCOUNT" + counts + "\nWIDTH " +
         std::to_string (points) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string (points) +
         "\nDATA " + data + "\n";
}

/** \brief A binary little-endian PLY header of one vertex element of \a points and \a properties
 * ("property float x\n..."). */
inline std::string
plyHeader (std::size_t points, const std::string& properties, const std::string& more = "")
{
  return "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string (points) + "\n" + properties + more +
         "end_header\n";
}

/** \brief The bytes of \a values, one after the other (host order: little-endian here). */
template <typename T>
std::vector<std::uint8_t>
bytesOf (const std::vector<T>& values)
{
  std::vector<std::uint8_t> bytes (values.size () * sizeof (T));
  if (!values.empty ())
    std::memcpy (bytes.data (), values.data (), bytes.size ());
  return bytes;
}

/** \brief x, y, z of \a n points on a wave, every \a nan_every th one NaN (0: none), as a flat list. */
template <typename T>
std::vector<T>
waveCoordinates (std::size_t n, std::size_t nan_every = 0)
{
  std::vector<T> xyz;
  for (std::size_t i = 0; i < n; ++i)
  {
    const double u = 0.01 * static_cast<double> (i % 97), v = 0.013 * static_cast<double> (i / 97);
    const bool nan = nan_every > 0 && i % nan_every == nan_every - 1;
    xyz.push_back (static_cast<T> (nan ? std::nan ("") : u));
    xyz.push_back (static_cast<T> (v));
    xyz.push_back (static_cast<T> (0.1 * std::sin (7.0 * u) * std::cos (5.0 * v)));
  }
  return xyz;
}

} // namespace test
} // namespace pcl_ppss
