add_executable(winnav main.cpp Commands.cpp WorldCommands.cpp)
target_link_libraries(winnav PRIVATE winnav_bench winnav_world CLI11::CLI11)
winnav_set_warnings(winnav)
set_target_properties(winnav PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
