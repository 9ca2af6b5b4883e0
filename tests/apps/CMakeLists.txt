# Tests of the comparison tool's reusable pieces (apps/common).
pggpm_add_test(test_apps_common test_seeds.cpp test_json_config.cpp test_tidy_csv.cpp test_summary.cpp
               test_job_runner.cpp test_progress.cpp)
target_include_directories(test_apps_common PRIVATE ${PROJECT_SOURCE_DIR}/apps/common)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)
target_link_libraries(test_apps_common PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
