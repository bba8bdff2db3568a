/// @file
/// Kept for existing includes: InputError lives in hosmo/core/error.hpp.
#pragma once

#include "hosmo/core/error.hpp"
