/// @file
/// Every component's umbrella header compiles on its own and together.
#include <gtest/gtest.h>

#include "hosmo/core.hpp"
#include "hosmo/diagnosis.hpp"
#include "hosmo/ident.hpp"
#include "hosmo/io.hpp"
#include "hosmo/sim.hpp"
#include "hosmo/tune.hpp"

TEST(Umbrella, HeadersOfEveryComponentCompile) {
  EXPECT_STREQ(hosmo::observer_kind_name(hosmo::ObserverKind::momentum), "momentum");
}
