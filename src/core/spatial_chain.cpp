/// @file
/// The one instantiation of the spatial chain for double (1..7 joints).
#include "hosmo/core/spatial_chain.hpp"

namespace hosmo {

template class SpatialChain<double, 1>;
template class SpatialChain<double, 2>;
template class SpatialChain<double, 3>;
template class SpatialChain<double, 4>;
template class SpatialChain<double, 5>;
template class SpatialChain<double, 6>;
template class SpatialChain<double, 7>;

}  // namespace hosmo
