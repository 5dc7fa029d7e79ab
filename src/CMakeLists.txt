# The input and output layer (grids, scenarios, value files, arguments): what the fuzz targets
# exercise, kept apart so that they build without the solvers and the verification.
add_library(hjzones_io
  arguments.cpp
  grid.cpp
  slab.cpp
  scenario.cpp
  value_margin.cpp
  solver_options.cpp
  value_file.cpp
  value_file_read.cpp
  hdf5_write_driver.cpp
  output_file.cpp
  resources.cpp
)
target_include_directories(hjzones_io PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_include_directories(hjzones_io SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(hjzones_io PUBLIC OpenMP::OpenMP_CXX fmt::fmt ${HDF5_C_LIBRARIES})
target_compile_definitions(hjzones_io PUBLIC HJZONES_VERSION="${PROJECT_VERSION}")

add_library(hjzones
  adversary.cpp
  aligned_array.cpp
  commonroad.cpp
  falsify.cpp
  frames_file.cpp
  perception.cpp
  trial_lattice.cpp
  verification_csv.cpp
  verify.cpp
  calibrate.cpp
  cairo_output.cpp
  chart.cpp
  contour.cpp
  interpolate.cpp
  plot.cpp
  progress.cpp
  quantise.cpp
  road.cpp
  scene.cpp
  scene_picture.cpp
  compute_job.cpp
  verification_jobs.cpp
  zone_checkpoint.cpp
  zone.cpp
  zone_csv.cpp
  zone_file.cpp
  zones.cpp
  solve_summary.cpp
)
target_include_directories(hjzones PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(hjzones PUBLIC hjzones_io)
target_link_libraries(hjzones PRIVATE PkgConfig::CAIRO ZLIB::ZLIB PkgConfig::NLOPT pugixml::pugixml
  nlohmann_json::nlohmann_json)

# The distributed solver's communicator over MPI (include/hjzones/mpi_comm.hpp).
if(HJZONES_MPI_BUILT)
  add_library(hjzones_mpi mpi_comm.cpp)
  target_link_libraries(hjzones_mpi PUBLIC hjzones_io PRIVATE MPI::MPI_CXX)
endif()
