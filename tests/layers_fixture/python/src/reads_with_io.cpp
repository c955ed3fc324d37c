// SPDX-License-Identifier: BSD-3-Clause
// The users of the library read clouds through io/: allowed (check_layers_io_users fails if it is refused).

#include <pcl_ppss/io/cloud_reader.h>
#include <pcl_ppss/io/point_attributes.h>
