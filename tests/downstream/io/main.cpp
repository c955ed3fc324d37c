// SPDX-License-Identifier: BSD-3-Clause
// A program that reads clouds through an installed pcl_ppss_io as a user would: it writes a binary
// PCD (by hand: the program links pcl_ppss::pcl_ppss_io alone), reads it whole and in chunks with
// the guarded reader, checks that a header promising more points than the file holds is refused,
// and writes colour rows into PCL points. Exit status 0 when every check passes.
#include <pcl_ppss/io/cloud_chunks.h>
#include <pcl_ppss/io/cloud_reader.h>
#include <pcl_ppss/io/container_header.h>
#include <pcl_ppss/io/point_attributes.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace {

int failures = 0;

void
check (bool ok, const char* what, const std::string& detail = "")
{
  std::printf ("  %-60s %s %s\n", what, ok ? "ok" : "FAILED", detail.c_str ());
  failures += ok ? 0 : 1;
}

/** A binary PCD of x, y, z whose header declares \a declared points and which holds \a points. */
void
writePcd (const std::string& path, std::size_t declared, std::size_t points)
{
  std::ofstream out (path, std::ios::binary);
  out << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << declared
      << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << declared << "\nDATA binary\n";
  for (std::size_t i = 0; i < points; ++i)
  {
    const float xyz[3] = {0.01f * static_cast<float> (i % 50), 0.02f * static_cast<float> (i / 50), 0.0f};
    out.write (reinterpret_cast<const char*> (xyz), sizeof (xyz));
  }
}

} // namespace

int
main ()
{
  const std::string path = "ppss_downstream_io.pcd", cut = "ppss_downstream_io_cut.pcd";
  writePcd (path, 1000, 1000);
  writePcd (cut, 1000, 10);
  pcl::PointCloud<pcl::PointXYZ> cloud, chunk, chunks_total;
  std::size_t non_finite = 0;
  std::string error;
  check (pcl_ppss::io::loadCloud (path, cloud, non_finite, error) && cloud.size () == 1000, "loadCloud", error);
  pcl_ppss::io::FileChunks chunks ({path}, 64);
  check (chunks.streamed () && chunks.rewind (error), "FileChunks streams a binary PCD", error);
  while (chunks.next (chunk, error))
    chunks_total += chunk;
  check (chunks_total.size () == cloud.size (), "the chunks hold the whole read's points");
  check (!pcl_ppss::io::loadCloud (cut, cloud, non_finite, error) &&
           error.find ("the header declares 1000 points") != std::string::npos,
         "a header promising more than the file holds is refused", error);
  const auto header = pcl_ppss::io::containerHeader (chunks_total, 1e-4, 0.0);
  check (header.input_points == 1000 && header.diagonal > 0.0, "containerHeader");
  pcl_ppss::refine::AttributeTable rows;
  rows.channels = 3;
  rows.values = {300.0f, 127.5f, -1.0f};
  chunk.resize (1);
  const auto colored = pcl_ppss::io::withAttributes<pcl::PointXYZRGB> (chunk, rows);
  check (colored[0].r == 255 && colored[0].g == 128 && colored[0].b == 0, "withAttributes");
  std::remove (path.c_str ());
  std::remove (cut.c_str ());
  std::printf ("%s\n", failures == 0 ? "all checks passed" : "some checks FAILED");
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
