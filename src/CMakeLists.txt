# The library, one folder and one static library per room (docs/architecture.md). Each room links
# only the rooms below it, so a call into a room above fails to link:
#
#   io            grids, interpolation, scenarios, value files, arguments, resources, progress
#   solver        the solver's summaries (the solver itself is header-only: include/hjzones/solve.hpp)
#   distributed   the communicator over MPI (built when MPI is found)
#   zones         the zone engine, zone files and checkpoints                      -> solver, io
#   pictures      Cairo output: slice pictures, charts, contours                    -> io
#   queries       Zone (a zone file opened for queries: the one interpolator), query CSV,
#                 compact export                                                    -> zones
#   verification  the protocol, the searches, their CSV files, the calibration      -> queries
#   scenes        CommonRoad scenes, roads, perception metrics                      -> queries, pictures
#   workflows     the compute, verify, falsify, tightness and calibration jobs      -> verification
#   hjzones       all of them: what the command line, the Python module and the tests link
#
# Private headers live in their room's folder and are included as "room/name.hpp" from another.

function(hjzones_room name)
  add_library(${name} ${ARGN})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                     PRIVATE ${PROJECT_SOURCE_DIR}/src)
endfunction()

# The input and output layer: what the fuzz targets exercise, kept apart so that they build
# without the solvers and the verification.
hjzones_room(hjzones_io
  io/aligned_array.cpp
  io/arguments.cpp
  io/chunk_filters.cpp
  io/grid.cpp
  io/grid_interpolator.cpp
  io/hdf5_write_driver.cpp
  io/interpolate.cpp
  io/output_file.cpp
  io/progress.cpp
  io/resources.cpp
  io/scenario.cpp
  io/slab.cpp
  io/solver_options.cpp
  io/value_file.cpp
  io/value_file_read.cpp
  io/value_margin.cpp
)
target_include_directories(hjzones_io SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(hjzones_io PUBLIC OpenMP::OpenMP_CXX fmt::fmt ${HDF5_C_LIBRARIES} PRIVATE ZLIB::ZLIB)
target_compile_definitions(hjzones_io PUBLIC HJZONES_VERSION="${PROJECT_VERSION}")

hjzones_room(hjzones_solver solver/solve_summary.cpp)
target_link_libraries(hjzones_solver PUBLIC hjzones_io)

hjzones_room(hjzones_zones
  zones/zone_checkpoint.cpp
  zones/zone_file.cpp
  zones/zones.cpp
)
target_link_libraries(hjzones_zones PUBLIC hjzones_solver PRIVATE ZLIB::ZLIB)

hjzones_room(hjzones_pictures
  pictures/cairo_output.cpp
  pictures/chart.cpp
  pictures/contour.cpp
  pictures/plot.cpp
)
target_link_libraries(hjzones_pictures PUBLIC hjzones_io PRIVATE PkgConfig::CAIRO)

hjzones_room(hjzones_queries
  queries/quantise.cpp
  queries/zone.cpp
  queries/zone_csv.cpp
)
target_link_libraries(hjzones_queries PUBLIC hjzones_zones)

hjzones_room(hjzones_verification
  verification/adversary.cpp
  verification/calibrate.cpp
  verification/falsify.cpp
  verification/tightness.cpp
  verification/trial_lattice.cpp
  verification/verification_csv.cpp
  verification/verify.cpp
)
target_link_libraries(hjzones_verification PUBLIC hjzones_queries PRIVATE PkgConfig::NLOPT)

hjzones_room(hjzones_scenes
  scenes/commonroad.cpp
  scenes/frames_file.cpp
  scenes/perception.cpp
  scenes/road.cpp
  scenes/scene.cpp
  scenes/scene_picture.cpp
)
target_link_libraries(hjzones_scenes PUBLIC hjzones_queries hjzones_pictures
  PRIVATE PkgConfig::CAIRO pugixml::pugixml nlohmann_json::nlohmann_json)

hjzones_room(hjzones_workflows
  workflows/compute_job.cpp
  workflows/verification_jobs.cpp
)
target_link_libraries(hjzones_workflows PUBLIC hjzones_verification)

add_library(hjzones INTERFACE)
target_link_libraries(hjzones INTERFACE hjzones_workflows hjzones_scenes)

# The distributed solver's communicator over MPI (include/hjzones/mpi_comm.hpp).
if(HJZONES_MPI_BUILT)
  hjzones_room(hjzones_mpi distributed/mpi_comm.cpp)
  target_link_libraries(hjzones_mpi PUBLIC hjzones_io PRIVATE MPI::MPI_CXX)
endif()
