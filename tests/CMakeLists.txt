# One GoogleTest binary per module. Labels: unit (hand-built inputs), integration (files on
# disk or several modules chained), needs-data (the shared real data; those tests skip when it
# is absent). `ctest -LE needs-data` runs everything that works without the shared data.
# (gtest_discover_tests cannot pass a list-valued LABELS, so each test carries one label.)
find_package(GTest REQUIRED)
include(GoogleTest)

# winnav_add_test(<name> <library> <sources>...): binary test_<name> linked to <library>.
function(winnav_add_test module library)
  add_executable(test_${module} ${ARGN})
  target_link_libraries(test_${module} PRIVATE ${library} GTest::gtest GTest::gmock
                                               GTest::gtest_main)
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${module} PRIVATE
                             WINNAV_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
  # Test names carry their label: suites named *RealData* need the shared data, *Files* and
  # *Integration* read files or chain modules; everything else is a unit test.
  gtest_discover_tests(test_${module}
    TEST_FILTER "-*RealData*:*Integration*:*Files*"
    PROPERTIES LABELS "unit"
    DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(test_${module}
    TEST_FILTER "*Integration*:*Files*"
    PROPERTIES LABELS "integration"
    DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(test_${module}
    TEST_FILTER "*RealData*"
    PROPERTIES LABELS "needs-data" TIMEOUT 120
    DISCOVERY_TIMEOUT 60)
endfunction()

winnav_add_test(core winnav_core core/test_core.cpp)
winnav_add_test(io winnav_io io/test_io_bad_files.cpp io/test_io_good_files.cpp)
winnav_add_test(graph winnav_graph graph/test_graph.cpp)
winnav_add_test(sim winnav_sim sim/test_views.cpp sim/test_navigation.cpp sim/test_episodes.cpp
                sim/test_batch_env.cpp)
# Replaces the global operator new, so it gets a binary of its own.
winnav_add_test(sim_alloc winnav_sim sim/test_no_alloc.cpp)
winnav_add_test(eval winnav_eval eval/test_metrics.cpp eval/test_submission.cpp eval/test_real_data.cpp
                eval/test_reward.cpp)
winnav_add_test(agents winnav_agents agents/test_agents.cpp agents/test_explored_graph.cpp)
winnav_add_test(world winnav_world world/test_house.cpp world/test_renderer.cpp
                world/test_instructions.cpp world/test_world_dataset.cpp world/test_augment.cpp)
target_link_libraries(test_world PRIVATE winnav_agents winnav_viz)
winnav_add_test(knowledge winnav_knowledge knowledge/test_locality_map.cpp knowledge/test_label_knowledge.cpp
                knowledge/test_image_knowledge.cpp)
target_link_libraries(test_knowledge PRIVATE winnav_world winnav_viz opencv_imgcodecs)
winnav_add_test(text winnav_text text/test_tokenizer.cpp)
winnav_add_test(features winnav_features features/test_feature_store.cpp features/test_semantic.cpp)
target_include_directories(test_features SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_include_directories(test_world SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(test_world PRIVATE ${OpenCV_LIBS})

# The sanitizer build has no program: the two checks below run it.
if(WINNAV_SANITIZE)
  return()
endif()
# The README's results tables are generated from docs/results/*.json (winnav results readme).
add_test(NAME Docs.ResultsTablesMatchTheirFiles
         COMMAND $<TARGET_FILE:winnav> results readme --readme ${CMAKE_SOURCE_DIR}/README.md
                 --results ${CMAKE_SOURCE_DIR}/docs/results --check)
# The command-line contract (shapes, JSON keys, one-line errors) on the checked-in tiny root.
add_test(NAME Cli.Contract COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh
                                   $<TARGET_FILE:winnav> ${CMAKE_SOURCE_DIR})
set_tests_properties(Cli.Contract PROPERTIES LABELS "integration" TIMEOUT 600)
# The hostile tester's cases of issue 21 (deep JSON, damaged checkpoints, a full disk, inputs as
# outputs, endless inputs), one table row each.
add_test(NAME Cli.HostileInputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_hostile.sh
                                        $<TARGET_FILE:winnav> ${CMAKE_SOURCE_DIR})
set_tests_properties(Cli.HostileInputs PROPERTIES LABELS "integration" TIMEOUT 600)
# The HTML report of a tiny run in headless Chromium (issue 20): DOM, decoded images, console.
add_test(NAME Report.OpensInABrowser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.sh
                                      $<TARGET_FILE:winnav> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(Report.OpensInABrowser PROPERTIES LABELS "integration" TIMEOUT 600)
# scripts/lsan_tracer_only.sh, which lets scripts/test.sh rerun a sanitizer test only when its one
# fault was LeakSanitizer's tracer crash, on the logs of a real ctest run of a tiny project.
add_test(NAME Scripts.LsanTracerOnlyRerunsNothingElse
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_lsan_tracer_only.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(Scripts.LsanTracerOnlyRerunsNothingElse PROPERTIES LABELS "unit" TIMEOUT 120)
# scripts/sr_by_length.py (R2R SR by path length, val_seen at val_unseen's lengths) on a hand-made root.
add_test(NAME Scripts.SrByLengthReweightsValSeen
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_sr_by_length.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(Scripts.SrByLengthReweightsValSeen PROPERTIES LABELS "unit" TIMEOUT 120)
# scripts/sr_by_map_quality.py (R2R SR by the predictor's accuracy along the path, per agent) on hand-made files.
add_test(NAME Scripts.SrByMapQualityGroupsPaths
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_sr_by_map_quality.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(Scripts.SrByMapQualityGroupsPaths PROPERTIES LABELS "unit" TIMEOUT 120)
# scripts/r2r_room_words.py (does the last room word name the goal's room type?) on a hand-made root.
add_test(NAME Scripts.RoomWordsMatchTheGoalsRegion
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_r2r_room_words.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(Scripts.RoomWordsMatchTheGoalsRegion PROPERTIES LABELS "unit" TIMEOUT 120)
