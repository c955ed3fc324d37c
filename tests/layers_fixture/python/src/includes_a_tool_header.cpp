// SPDX-License-Identifier: BSD-3-Clause
// The bindings reach samples/ through pcl_ppss_tool_common's include directory: refused.

#include "tool_common.h"
