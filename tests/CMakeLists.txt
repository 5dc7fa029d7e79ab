find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(hjzones_tests
  grid_test.cpp
  plot_test.cpp
  derivatives_test.cpp
  convergence_test.cpp
  stability_test.cpp
  godunov_test.cpp
  solver_test.cpp
  systems_test.cpp
  maneuver_systems_test.cpp
  value_file_test.cpp
  scenario_test.cpp
  zones_test.cpp
  guards_test.cpp
  zone_checkpoint_test.cpp
  frames_test.cpp
  verification_test.cpp
  free_ego_test.cpp
  zone_query_test.cpp
  scene_test.cpp
  perception_test.cpp
  quantise_test.cpp
  value_margin_test.cpp
  tightness_test.cpp
)
target_link_libraries(hjzones_tests PRIVATE hjzones GTest::gtest_main PkgConfig::CAIRO ZLIB::ZLIB)
target_compile_definitions(hjzones_tests PRIVATE
  HJZONES_CLI="$<TARGET_FILE:hjzones_cli>")
target_compile_definitions(hjzones_tests PRIVATE HJZONES_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  HJZONES_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs" HJZONES_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(hjzones_tests DISCOVERY_TIMEOUT 60)

add_test(NAME cli_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:hjzones_cli>
  $<BOOL:${HJZONES_SANITIZE}>)
add_test(NAME cli_bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.sh
  $<TARGET_FILE:hjzones_cli> $<BOOL:${HJZONES_SANITIZE}>)
add_test(NAME cli_bad_input_commands COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_commands_test.sh
  $<TARGET_FILE:hjzones_cli> $<BOOL:${HJZONES_SANITIZE}>)

# The distributed solve under mpirun on 1 to 4 ranks (oversubscribed: this machine may have
# fewer cores; a rank that fails out of step with the others hangs them: the timeout ends it),
# and `hjzones compute` under mpirun. Under the sanitizers (20-40 times slower) only the solver's
# tests on 2 ranks. Open MPI refuses to run as root unless told; its library's allocations at
# exit are not this project's leaks.
if(HJZONES_MPI_BUILT)
  add_executable(hjzones_mpi_tests mpi_solve_test.cpp mpi_zones_test.cpp mpi_verification_test.cpp)
  target_link_libraries(hjzones_mpi_tests PRIVATE hjzones hjzones_mpi GTest::gtest)
  target_compile_definitions(hjzones_mpi_tests PRIVATE
    HJZONES_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  set(mpi_rank_counts 1 2 3 4)
  set(mpi_solve_filter "DistributedSolve.*")
  if(HJZONES_SANITIZE)  # the exchange, the slab kernel's offsets, stop and resume; not the matrix
    set(mpi_rank_counts 2)
    set(mpi_solve_filter "DistributedSolve.Air3D*:DistributedSolve.Ghost*:DistributedSolve.Stop*:DistributedSolve.Refuses*")
  else()
    add_test(NAME cli_mpi COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_mpi_test.sh
      $<TARGET_FILE:hjzones_cli> ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scenarios)
    set_tests_properties(cli_mpi PROPERTIES PROCESSORS 2 TIMEOUT 600)
  endif()
  # The solver on 1-4 ranks; the zones (the demos, which take longer) on 2 and 4, and on 3 as
  # files in cli_mpi.
  set(mpi_zone_rank_counts 2 4)
  if(HJZONES_SANITIZE)
    set(mpi_zone_rank_counts)
  endif()
  foreach(np ${mpi_rank_counts})
    add_test(NAME mpi_solve_np${np} COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np}
      --oversubscribe ${MPIEXEC_PREFLAGS} $<TARGET_FILE:hjzones_mpi_tests>
      --gtest_filter=${mpi_solve_filter} ${MPIEXEC_POSTFLAGS})
    list(APPEND mpi_tests mpi_solve_np${np})
  endforeach()
  foreach(np ${mpi_zone_rank_counts})
    add_test(NAME mpi_zones_np${np} COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np}
      --oversubscribe ${MPIEXEC_PREFLAGS} $<TARGET_FILE:hjzones_mpi_tests>
      --gtest_filter=DistributedZones.* ${MPIEXEC_POSTFLAGS})
    list(APPEND mpi_tests mpi_zones_np${np})
  endforeach()
  foreach(t ${mpi_tests})
    string(REGEX REPLACE ".*_np" "" np ${t})
    set_tests_properties(${t} PROPERTIES PROCESSORS ${np} TIMEOUT 300 ENVIRONMENT
      "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;ASAN_OPTIONS=detect_leaks=0")
  endforeach()
endif()
