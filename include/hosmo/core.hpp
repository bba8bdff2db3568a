/// @file
/// Umbrella header of the hosmo::core component: every public header of it.
#pragma once

#include "hosmo/core/diagnoser.hpp"
#include "hosmo/core/dispatch.hpp"
#include "hosmo/core/eigen_blocking.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/core/filters.hpp"
#include "hosmo/core/linalg.hpp"
#include "hosmo/core/metrics.hpp"
#include "hosmo/core/model.hpp"
#include "hosmo/core/number.hpp"
#include "hosmo/core/momentum.hpp"
#include "hosmo/core/planar_arm.hpp"
#include "hosmo/core/random.hpp"
#include "hosmo/core/records.hpp"
#include "hosmo/core/residual.hpp"
#include "hosmo/core/robot.hpp"
#include "hosmo/core/sub_optimal.hpp"
#include "hosmo/core/super_twisting.hpp"
#include "hosmo/core/trajectory.hpp"
