// The headers most test programs include, compiled once for all of them (tests/CMakeLists.txt,
// target_precompile_headers): they are most of each test program's compile time.
#pragma once
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/image.h"
#include "mesh/scene_loader.h"
#include "radiosity/bake.h"
#include "whitted/path_tracer.h"
