// SPDX-License-Identifier: BSD-3-Clause
// A benchmark reaching samples/ by a relative path: refused.

#include "../samples/tool_common.h"
