# Targets that use LibTorch: models/ (tensors only: core + LibTorch), train/ (joins the models
# to the procedural world and the feature stores) and experiments/ (the demo, its child-process
# job pool and the result tables, on top of train), with one test binary each. Included from the
# top-level CMakeLists.txt after src/ and tests/, so winnav_add_module and winnav_add_test exist;
# package targets are directory-scoped, hence found again here.
find_package(Torch REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)

winnav_add_module(models SOURCES ${CMAKE_SOURCE_DIR}/src/models/ViewCnn.cpp
                  ${CMAKE_SOURCE_DIR}/src/models/LocalityPredictor.cpp
                  ${CMAKE_SOURCE_DIR}/src/models/TextEncoder.cpp
                  ${CMAKE_SOURCE_DIR}/src/models/CrossModal.cpp
                  ${CMAKE_SOURCE_DIR}/src/models/FastDropout.cpp
                  ${CMAKE_SOURCE_DIR}/src/models/NavAgent.cpp
                  ${CMAKE_SOURCE_DIR}/src/models/StateDict.cpp
                  DEPS winnav_core ${TORCH_LIBRARIES})
set(WINNAV_TRAIN_SOURCES
    # the view CNN and its room classifier
    CnnTrainer.cpp CnnViews.cpp RoomClassifier.cpp
    # the Locality Predictor: data, scoring, run folder, fit loop
    LocalityTrainConfig.cpp LocalityData.cpp LocalityScoring.cpp LocalityRun.cpp LocalityTrainer.cpp
    # the navigation agents: context, map source, step input, rollout, losses, evaluation, fit loop
    AgentTrainConfig.cpp AgentContext.cpp EgoMaps.cpp StepInput.cpp Rollout.cpp AgentLosses.cpp AgentEval.cpp
    AgentTrainer.cpp
    # data-parallel ranks over c10d / Gloo
    Distributed.cpp GradientSync.cpp
    # shared by the three trainers
    RunFolder.cpp
    # a trained agent to and from PyTorch state dicts
    Interop.cpp)
list(TRANSFORM WINNAV_TRAIN_SOURCES PREPEND ${CMAKE_SOURCE_DIR}/src/train/)
winnav_add_module(train SOURCES ${WINNAV_TRAIN_SOURCES}
                  DEPS winnav_models winnav_features winnav_world winnav_knowledge winnav_eval winnav_agents
                  winnav_text winnav_viz)
target_include_directories(winnav_train SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(winnav_train PRIVATE ${WINNAV_OPENCV_LIBS})
winnav_add_module(experiments SOURCES ${CMAKE_SOURCE_DIR}/src/experiments/ResultsTable.cpp
                  ${CMAKE_SOURCE_DIR}/src/experiments/Scores.cpp
                  ${CMAKE_SOURCE_DIR}/src/experiments/LocalityTables.cpp
                  ${CMAKE_SOURCE_DIR}/src/experiments/BenchTables.cpp
                  ${CMAKE_SOURCE_DIR}/src/experiments/TrainJobs.cpp
                  ${CMAKE_SOURCE_DIR}/src/experiments/Demo.cpp
                  ${CMAKE_SOURCE_DIR}/src/experiments/ResultsFile.cpp
                  ${CMAKE_SOURCE_DIR}/src/experiments/Report.cpp
                  DEPS winnav_train winnav_model_bench winnav_experiments_base winnav_agents winnav_eval winnav_viz)

# The feature store and the LibTorch models on synthetic inputs (the other benchmarks are in
# winnav_bench, src/).
winnav_add_module(model_bench SOURCES ${CMAKE_SOURCE_DIR}/src/bench/ModelBench.cpp
                  ${CMAKE_SOURCE_DIR}/src/bench/FeatureStoreBench.cpp
                  DEPS winnav_bench winnav_bench_world winnav_features winnav_train)

if(WINNAV_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  winnav_add_test(models winnav_models ${CMAKE_SOURCE_DIR}/tests/models/test_view_cnn.cpp
                  ${CMAKE_SOURCE_DIR}/tests/models/test_locality_predictor.cpp
                  ${CMAKE_SOURCE_DIR}/tests/models/test_text_encoder.cpp
                  ${CMAKE_SOURCE_DIR}/tests/models/test_cross_modal.cpp
                  ${CMAKE_SOURCE_DIR}/tests/models/test_nav_agent.cpp
                  ${CMAKE_SOURCE_DIR}/tests/models/test_state_dict.cpp)
  target_link_libraries(test_models PRIVATE nlohmann_json::nlohmann_json)
  winnav_add_test(train winnav_train ${CMAKE_SOURCE_DIR}/tests/train/test_cnn_trainer.cpp
                  ${CMAKE_SOURCE_DIR}/tests/train/test_locality_trainer.cpp
                  ${CMAKE_SOURCE_DIR}/tests/train/test_agent_trainer.cpp
                  ${CMAKE_SOURCE_DIR}/tests/train/test_reverie_agent.cpp
                  ${CMAKE_SOURCE_DIR}/tests/train/test_step_input.cpp)
  # The trainer's internal units (the step-input adapter, the losses) are tested directly.
  target_include_directories(test_train PRIVATE ${CMAKE_SOURCE_DIR}/src/train)
  winnav_add_test(experiments winnav_experiments ${CMAKE_SOURCE_DIR}/tests/experiments/test_experiments.cpp)
endif()
