// SPDX-License-Identifier: BSD-3-Clause
// A stream file decoded for a tool, and the checks and messages of its result (tool_common.h).
#include "tool_common.h"

#include <pcl/console/print.h>

#include <cmath>
#include <sstream>

namespace pcl_ppss {
namespace tools {

int
maxStreamLevel ()
{
  return static_cast<int> (codec::max_stream_levels);
}

bool
decodeStreamFile (const std::string& path, PPSSCodec<pcl::PointXYZ>& codec, pcl::PointCloud<pcl::PointNormal>& cloud,
                  int level)
{
  std::vector<std::uint8_t> bytes;
  if (!readFileBytes (path, bytes))
    return false;
  std::istringstream stream (std::string (bytes.begin (), bytes.end ()));
  bytes = {};
  bool ok;
  {
    const ScopedQuietConsole quiet; // the error is printed below, once
    ok = codec.decode (stream, cloud, level);
  }
  if (!ok)
    pcl::console::print_error ("%s: %s.\n", path.c_str (), withoutClassTag (codec.getErrorMessage ()).c_str ());
  return ok;
}

bool
checkFinitePoints (const std::string& path, const pcl::PointCloud<pcl::PointNormal>& cloud)
{
  const float limit = static_cast<float> (max_gain * max_coordinate);
  for (const auto& p : cloud)
    if (!(std::abs (p.x) <= limit && std::abs (p.y) <= limit && std::abs (p.z) <= limit))
    {
      pcl::console::print_error ("%s: the result has a point at (%g, %g, %g), non-finite or beyond %g; give smaller "
                                 "-gains.\n",
                                 path.c_str (), p.x, p.y, p.z, static_cast<double> (limit));
      return false;
    }
  return true;
}

std::string
withoutClassTag (const std::string& message)
{
  const std::size_t end = message.find ("] ");
  if (message.rfind ("[pcl_ppss::", 0) != 0 || end == std::string::npos)
    return message;
  return message.substr (end + 2);
}

} // namespace tools
} // namespace pcl_ppss
