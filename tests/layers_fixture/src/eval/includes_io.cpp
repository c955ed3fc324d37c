// SPDX-License-Identifier: BSD-3-Clause
// eval/ is part of pcl_ppss, io/ of pcl_ppss_io (PCL's io): no layer of the library includes io/.

#include <pcl_ppss/io/cloud_reader.h>
