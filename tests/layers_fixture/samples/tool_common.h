// SPDX-License-Identifier: BSD-3-Clause
// A tools' header: any pcl_ppss/ header is theirs to include, but not the library's internals.
#pragma once

#include <pcl_ppss/impl/point_fields.hpp>
#include <pcl_ppss/ppss_refiner.h>
