# Three programs from one set of command groups (Commands.h), each linking only what its commands
# need, so that a command starts no slower than it must:
# - winnav (LeanProgram.cpp, tier 0): what users run; the simulator, metrics, rule agents and
#   tokenizer, with no OpenCV, HDF5 or LibTorch;
# - winnav-world (LeanProgram.cpp, tier 1): and the procedural world, the Locality Knowledge and
#   the pictures (OpenCV);
# - winnav-torch (ModelProgram.cpp): every command, with HDF5 and LibTorch.
# A program hands a command line it does not run, unchanged, to the one beside it that does.
add_library(winnav_cli_core OBJECT main.cpp Commands.cpp TextCommands.cpp)
target_link_libraries(winnav_cli_core PUBLIC winnav_bench winnav_experiments_base winnav_agents winnav_text
                      CLI11::CLI11)
winnav_set_warnings(winnav_cli_core)
add_library(winnav_cli_world OBJECT WorldCommands.cpp KnowledgeCommands.cpp)
target_link_libraries(winnav_cli_world PUBLIC winnav_cli_core winnav_bench_world winnav_world winnav_knowledge
                      winnav_viz)
winnav_set_warnings(winnav_cli_world)

add_executable(winnav-torch ModelProgram.cpp FeatureCommands.cpp CnnCommands.cpp LocalityCommands.cpp
               AgentCommands.cpp DemoCommands.cpp ResultsCommands.cpp InteropCommands.cpp)
target_link_libraries(winnav-torch PRIVATE winnav_cli_core winnav_cli_world winnav_experiments winnav_model_bench
                      winnav_features winnav_train)
winnav_set_warnings(winnav-torch)

add_executable(winnav-world LeanProgram.cpp)
target_compile_definitions(winnav-world PRIVATE WINNAV_TIER=1)
target_link_libraries(winnav-world PRIVATE winnav_cli_core winnav_cli_world)
winnav_set_warnings(winnav-world)

add_executable(winnav LeanProgram.cpp)
target_compile_definitions(winnav PRIVATE WINNAV_TIER=0)
target_link_libraries(winnav PRIVATE winnav_cli_core)
winnav_set_warnings(winnav)
# Building winnav builds the programs it hands command lines to.
add_dependencies(winnav winnav-world winnav-torch)
set_target_properties(winnav winnav-world winnav-torch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
