// SPDX-License-Identifier: BSD-3-Clause
// A core below the shells: io/ sits above it.

#include <pcl_ppss/io/cloud_chunks.h>
