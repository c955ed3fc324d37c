// SPDX-License-Identifier: BSD-3-Clause
// A core header that includes a shell: scripts/check_layers.py must refuse this tree (test check_layers_refuses).
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/ppss_refiner.h>
