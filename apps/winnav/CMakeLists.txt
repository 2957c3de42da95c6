add_executable(winnav main.cpp Commands.cpp WorldCommands.cpp FeatureCommands.cpp CnnCommands.cpp KnowledgeCommands.cpp
               LocalityCommands.cpp TextCommands.cpp AgentCommands.cpp DemoCommands.cpp
               ResultsCommands.cpp)
target_link_libraries(winnav PRIVATE winnav_experiments winnav_bench winnav_world winnav_features winnav_train
                      winnav_knowledge winnav_viz winnav_text winnav_agents CLI11::CLI11)
winnav_set_warnings(winnav)
set_target_properties(winnav PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
