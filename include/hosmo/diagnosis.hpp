/// @file
/// Umbrella header of the hosmo::diagnosis component: every public header of it.
#pragma once

#include "hosmo/diagnosis/diagnosis.hpp"
