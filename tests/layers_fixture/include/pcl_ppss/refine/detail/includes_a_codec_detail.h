// SPDX-License-Identifier: BSD-3-Clause
// An internal header of the refine layer that includes an internal header of the codec layer above it:
// scripts/check_layers.py must refuse it too (test check_layers_refuses_detail).
#pragma once

#include <pcl_ppss/refine/hierarchy.h>
#include <pcl_ppss/codec/detail/range_coder.h>
