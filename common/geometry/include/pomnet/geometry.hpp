#pragma once
// All of pomnet::geometry.
#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/geometry/grid.hpp"
#include "pomnet/geometry/rectangles.hpp"
