// SPDX-License-Identifier: BSD-3-Clause
// A top-level source is a shell: eval/ sits above it.

#include <pcl_ppss/eval/error_measures.h>
