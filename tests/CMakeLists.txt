find_package(GTest REQUIRED)
find_package(Ceres REQUIRED)

add_library(hosmo_test_support INTERFACE)
target_include_directories(hosmo_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(hosmo_test_support INTERFACE
  HOSMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HOSMO_BINARY="$<TARGET_FILE:hosmo>")

# hosmo_test(NAME SOURCES... [COST SECONDS]): COST, a rough run time of each
# of its tests, makes ctest -j start them first (see "Scheduling" below).
function(hosmo_test name)
  cmake_parse_arguments(T "" "COST" "" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE hosmo_io hosmo_diagnosis hosmo_sim hosmo_core hosmo_test_support
                        GTest::gtest_main hosmo_warnings ${HOSMO_TEST_EXTRA_LIBS})
  set(props TIMEOUT 300)
  if(T_COST)
    list(APPEND props COST ${T_COST})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

include(GoogleTest)
hosmo_test(test_planar_arm test_planar_arm.cpp)
target_link_libraries(test_planar_arm PRIVATE Ceres::ceres)
hosmo_test(test_simulator test_simulator.cpp)
hosmo_test(test_io test_io.cpp)
hosmo_test(test_cli test_cli.cpp)
add_dependencies(test_cli hosmo)
hosmo_test(test_identification test_identification.cpp)
target_link_libraries(test_identification PRIVATE hosmo_ident)
hosmo_test(test_observers test_observers.cpp)
hosmo_test(test_spatial test_spatial.cpp)
hosmo_test(test_spatial_robot test_spatial_robot.cpp)
target_link_libraries(test_spatial_robot PRIVATE hosmo_ident hosmo_io hosmo_sim hosmo_tune)
target_link_libraries(test_spatial PRIVATE hosmo_ident)
hosmo_test(test_spatial_runtime test_spatial_runtime.cpp)
target_link_libraries(test_spatial_runtime PRIVATE hosmo_tune)
# Orocos KDL (Debian liborocos-kdl-dev) is a test oracle only.
find_package(orocos_kdl REQUIRED)
hosmo_test(test_spatial_kdl test_spatial_kdl.cpp)
target_include_directories(test_spatial_kdl PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(test_spatial_kdl PRIVATE ${orocos_kdl_LIBRARIES})
hosmo_test(test_diagnosis test_diagnosis.cpp)
target_link_libraries(test_diagnosis PRIVATE hosmo_ident)
hosmo_test(test_tune test_tune.cpp)
target_link_libraries(test_tune PRIVATE hosmo_tune hosmo_ident)
if(TARGET hosmo_cli)
  hosmo_test(test_property test_property.cpp COST 15)
  target_link_libraries(test_property PRIVATE hosmo_cli)
endif()

# The layering of docs/architecture.md, checked over the #include lines.
add_test(NAME Layers.NoForbiddenInclude
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-layers.sh ${PROJECT_SOURCE_DIR})
add_test(NAME Layers.CheckFailsOnAForbiddenInclude
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers_selftest.sh ${PROJECT_SOURCE_DIR})
# Each umbrella header holds every public header of its component.
add_test(NAME Umbrella.ListsEveryPublicHeader
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-umbrellas.sh ${PROJECT_SOURCE_DIR})
hosmo_test(test_umbrella test_umbrella.cpp)
target_link_libraries(test_umbrella PRIVATE hosmo_tune hosmo_ident)

# hosmo campaign and tune under MPI: the same bytes for any rank count, a
# campaign killed midway resumes, bad campaign files are refused.
if(TARGET hosmo)
  if(HOSMO_SANITIZE)
    set(_campaign_mpi nompi)
  else()
    set(_campaign_mpi mpi)
  endif()
  add_test(NAME Campaign.RanksResumeAndRefusals
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign.sh $<TARGET_FILE:hosmo> ${PROJECT_SOURCE_DIR} ${_campaign_mpi})
endif()

# A 6-joint arm (the UR5e) through simulate, identify, tune, observe and
# evaluate: its abrupt faults found on their joints within 20 ms.  Release
# only: under the sanitizers it took 195 s even with 5 evaluations, and CI's
# time budget is tight (the 6-joint model and tune paths run there through
# the spatial and campaign tests).
if(TARGET hosmo AND NOT HOSMO_SANITIZE)
  add_test(NAME Spatial.Ur5eFromLogsToADeployedObserver
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/spatial_pipeline.sh $<TARGET_FILE:hosmo>
                   ${PROJECT_SOURCE_DIR} ur5e configs/robots/ur5e.yaml 6 30)
  # The iiwa with the observer that meets the 20 ms targets on it at 30
  # evaluations (docs/spatial.md §9; Super-Twisting needs the full tune).
  add_test(NAME Spatial.KukaIiwa14FromLogsToADeployedObserver
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/spatial_pipeline.sh $<TARGET_FILE:hosmo>
                   ${PROJECT_SOURCE_DIR} iiwa configs/robots/kuka_iiwa14.yaml 7 30 momentum motion)
endif()

# Every verb's output on the bundled data, byte for byte (tests/verb_digests.sh;
# --update rewrites the digests when a change of output is intended).  Release
# only: the sanitizer build's other optimisation level may round differently.
if(NOT HOSMO_SANITIZE AND TARGET hosmo)
  add_test(NAME Regression.EveryVerbOutputMatchesItsDigest
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/verb_digests.sh $<TARGET_FILE:hosmo> ${PROJECT_SOURCE_DIR})
  # Skipped (77) on numerics other than tests/data/numerics.txt's.
  set_tests_properties(Regression.EveryVerbOutputMatchesItsDigest PROPERTIES SKIP_RETURN_CODE 77)
endif()

# Scheduling.  A clean build has no ctest timing history, so ctest -j runs
# the tests in the order above and the longest ones (added last) ran alone
# at the end on one core: 56 s of the Release suite's 126 s, minutes under
# the sanitizers.  Their COST (Release seconds, measured) makes ctest start
# them first; once ctest has timed a run, its own history takes over.
if(TARGET hosmo)
  set_tests_properties(Campaign.RanksResumeAndRefusals PROPERTIES COST 46)
endif()
if(TARGET hosmo AND NOT HOSMO_SANITIZE)
  set_tests_properties(Spatial.Ur5eFromLogsToADeployedObserver PROPERTIES COST 29)
  set_tests_properties(Spatial.KukaIiwa14FromLogsToADeployedObserver PROPERTIES COST 30)
endif()
