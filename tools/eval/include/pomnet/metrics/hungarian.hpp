#pragma once
// The Hungarian solver of pomnet::track (fusion-server/track), under the
// names pomnet::metrics has always used. One implementation in the tree.

#include "pomnet/track/hungarian.hpp"

namespace pomnet::metrics {

using track::Assignment;
using track::CostMatrix;
using track::hungarian;

}  // namespace pomnet::metrics
