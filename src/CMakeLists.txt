add_library(hjzones
  adversary.cpp
  falsify.cpp
  trial_lattice.cpp
  verification_csv.cpp
  verify.cpp
  calibrate.cpp
  arguments.cpp
  cairo_output.cpp
  chart.cpp
  contour.cpp
  grid.cpp
  hdf5_write_driver.cpp
  interpolate.cpp
  output_file.cpp
  plot.cpp
  progress.cpp
  resources.cpp
  scenario.cpp
  value_file.cpp
  value_file_read.cpp
  zone_checkpoint.cpp
  zone.cpp
  zone_file.cpp
  zones.cpp
  solve_summary.cpp
  solver_options.cpp
)
target_include_directories(hjzones PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_include_directories(hjzones SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(hjzones PUBLIC OpenMP::OpenMP_CXX fmt::fmt ${HDF5_C_LIBRARIES})
target_link_libraries(hjzones PRIVATE PkgConfig::CAIRO ZLIB::ZLIB PkgConfig::NLOPT)
target_compile_definitions(hjzones PUBLIC HJZONES_VERSION="${PROJECT_VERSION}")
