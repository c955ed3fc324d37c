// SPDX-License-Identifier: BSD-3-Clause
// The main() of every test binary: GoogleTest takes its own flags first, then --data-dir=DIR.
#include "test_data.h"

#include <gtest/gtest.h>

#include <string>

namespace pcl_ppss {
namespace test {
std::string data_dir; // set by main()

const std::string&
dataDir ()
{
  return data_dir;
}

std::string
dataPath (const std::string& name)
{
  return data_dir + "/" + name;
}

} // namespace test
} // namespace pcl_ppss

int
main (int argc, char** argv)
{
  ::testing::InitGoogleTest (&argc, argv);
  const std::string key = "--data-dir=";
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg.compare (0, key.size (), key) == 0)
      pcl_ppss::test::data_dir = arg.substr (key.size ());
  }
  return RUN_ALL_TESTS ();
}
