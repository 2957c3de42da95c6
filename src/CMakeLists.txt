winnav_add_module(core SOURCES core/Error.cpp core/Log.cpp core/Parallel.cpp core/ChildProcess.cpp core/Paths.cpp core/PhaseClock.cpp core/RoomTypes.cpp core/AtomicFile.cpp core/BoundedRead.cpp
                  DEPS Threads::Threads spdlog::spdlog)
winnav_add_module(io SOURCES io/JsonReader.cpp io/Connectivity.cpp io/Episodes.cpp
                  io/ReverieObjects.cpp io/RoomLabels.cpp io/DatasetPaths.cpp io/CategoryMapping.cpp
                  DEPS winnav_core nlohmann_json::nlohmann_json)
winnav_add_module(graph SOURCES graph/NavGraph.cpp graph/GraphSet.cpp DEPS winnav_io)
winnav_add_module(sim SOURCES sim/Views.cpp sim/Navigation.cpp sim/CandidateTable.cpp
                  sim/EpisodeSet.cpp sim/ObjectIndex.cpp sim/BatchEnv.cpp DEPS winnav_graph)
winnav_add_module(eval SOURCES eval/Metrics.cpp eval/Submission.cpp eval/Evaluator.cpp eval/TaskData.cpp eval/Reward.cpp
                  eval/RoomStops.cpp
                  DEPS winnav_sim)
winnav_add_module(agents SOURCES agents/RuleAgents.cpp agents/ExploredGraph.cpp DEPS winnav_eval)
target_compile_definitions(winnav_core PRIVATE
  WINNAV_DEFAULT_DATA_DIR="${WINNAV_DEFAULT_DATA_DIR}"
  WINNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The calibration asset is compiled in, so the generator runs where the real data is absent.
file(READ ${CMAKE_SOURCE_DIR}/assets/world/mp3d_calibration.json WINNAV_CALIBRATION_JSON)
configure_file(world/CalibrationAsset.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/CalibrationAsset.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_SOURCE_DIR}/assets/world/mp3d_calibration.json)
winnav_add_module(world SOURCES world/House.cpp world/Camera.cpp world/Calibration.cpp
                  world/HouseGenerator.cpp world/SceneGraph.cpp world/WorldDataset.cpp
                  ${CMAKE_CURRENT_BINARY_DIR}/CalibrationAsset.cpp world/Renderer.cpp
                  world/Instructions.cpp world/Augment.cpp world/ImageFile.cpp
                  DEPS winnav_graph ${WINNAV_OPENCV_LIBS} PNG::PNG)
target_include_directories(winnav_world SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

winnav_add_module(features SOURCES features/FeatureStore.cpp features/SemanticSensor.cpp features/ObjectCategories.cpp
                  DEPS winnav_world ${HDF5_C_LIBRARIES})
target_include_directories(winnav_features SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})

winnav_add_module(knowledge SOURCES knowledge/LocalityMap.cpp knowledge/LocalityMapTable.cpp knowledge/Knowledge.cpp
                  knowledge/LabelKnowledge.cpp knowledge/Adjacency.cpp knowledge/ImageKnowledge.cpp DEPS winnav_world)

# Pictures for people (plans, heat maps, locality maps, learning curves); the algorithms only
# compute what is drawn.
winnav_add_module(viz SOURCES viz/RoomColours.cpp viz/PlanDrawing.cpp
                  viz/AdjacencyDrawing.cpp viz/LocalityMapDrawing.cpp viz/Curves.cpp
                  DEPS winnav_knowledge winnav_world ${WINNAV_OPENCV_LIBS})
target_include_directories(winnav_viz SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
winnav_add_module(text SOURCES text/Tokenizer.cpp DEPS winnav_core ICU::uc)

# What the programs without LibTorch need beyond the modules above (apps/winnav/CMakeLists.txt):
# the benchmarks of the simulator and the metrics (winnav), of the world (winnav-world), and the
# experiments' tables and rule-agent baselines. The feature-store and model benchmarks and the
# rest of experiments/ are in cmake/torch_modules.cmake.
winnav_add_module(bench SOURCES bench/NaiveEnv.cpp bench/EnvBench.cpp bench/EvalBench.cpp DEPS winnav_agents)
winnav_add_module(bench_world SOURCES bench/WorldBench.cpp DEPS winnav_world)
winnav_add_module(experiments_base SOURCES experiments/Table.cpp experiments/Baselines.cpp
                  DEPS winnav_agents winnav_eval)
