add_executable(hjzones_cli main.cpp flags.cpp bench_command.cpp plot_command.cpp solve_command.cpp verify_command.cpp zone_commands.cpp scene_command.cpp)
target_link_libraries(hjzones_cli PRIVATE hjzones CLI11::CLI11)
set_target_properties(hjzones_cli PROPERTIES OUTPUT_NAME hjzones)
