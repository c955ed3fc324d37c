// SPDX-License-Identifier: BSD-3-Clause
// io/ sits above the shells, beside eval/: the shells' templates are its to include, eval's headers not.

#include <pcl_ppss/impl/point_fields.hpp>
#include <pcl_ppss/eval/error_measures.h>
