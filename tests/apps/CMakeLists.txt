# Tests of the comparison tool's reusable pieces (apps/common).
pggpm_add_test(test_apps_common test_seeds.cpp test_json_config.cpp test_tidy_csv.cpp test_summary.cpp
               test_job_runner.cpp test_progress.cpp)
target_include_directories(test_apps_common PRIVATE ${PROJECT_SOURCE_DIR}/apps/common)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)
target_link_libraries(test_apps_common PRIVATE nlohmann_json::nlohmann_json Threads::Threads)

# The comparison tool itself: a tiny-budget run (outputs, CSV header and rows, config
# round trip, --jobs independence) and clear failures for bad flags and config keys.
if(PGGPM_BUILD_APPS)
  set(_tp_check ${CMAKE_CURRENT_SOURCE_DIR}/check_train_pendulum.cmake)
  set(_tp_out ${CMAKE_CURRENT_BINARY_DIR}/train_pendulum_out)
  add_test(NAME apps.train_pendulum.tiny_run
           COMMAND ${CMAKE_COMMAND} -DMODE=run -DEXE=$<TARGET_FILE:train_pendulum> -DOUT=${_tp_out}/run
                   -P ${_tp_check})
  add_test(NAME apps.train_pendulum.bad_flag
           COMMAND ${CMAKE_COMMAND} -DMODE=fail -DEXE=$<TARGET_FILE:train_pendulum> -DOUT=${_tp_out}/bad_flag
                   "-DARGS=--no_such_flag;1" -DEXPECT=--no_such_flag -P ${_tp_check})
  add_test(NAME apps.train_pendulum.bad_value
           COMMAND ${CMAKE_COMMAND} -DMODE=fail -DEXE=$<TARGET_FILE:train_pendulum> -DOUT=${_tp_out}/bad_value
                   "-DARGS=--imaginary_fraction;1.5" -DEXPECT=imaginary_fraction -P ${_tp_check})
  add_test(NAME apps.train_pendulum.bad_enum
           COMMAND ${CMAKE_COMMAND} -DMODE=fail -DEXE=$<TARGET_FILE:train_pendulum> -DOUT=${_tp_out}/bad_enum
                   "-DARGS=--noise;pink" "-DEXPECT=--noise: unknown value 'pink' (expected gaussian|ou|none)"
                   -P ${_tp_check})
  file(WRITE ${_tp_out}/bad_key.json "{\"horizon\": 2, \"no_such_key\": 1}\n")
  add_test(NAME apps.train_pendulum.bad_json_key
           COMMAND ${CMAKE_COMMAND} -DMODE=fail -DEXE=$<TARGET_FILE:train_pendulum> -DOUT=${_tp_out}/bad_key
                   "-DARGS=--config;${_tp_out}/bad_key.json" -DEXPECT=no_such_key -P ${_tp_check})
  file(WRITE ${_tp_out}/bad_type.json "{\"horizon\": \"two\"}\n")
  add_test(NAME apps.train_pendulum.bad_json_type
           COMMAND ${CMAKE_COMMAND} -DMODE=fail -DEXE=$<TARGET_FILE:train_pendulum> -DOUT=${_tp_out}/bad_type
                   "-DARGS=--config;${_tp_out}/bad_type.json" -DEXPECT=horizon -P ${_tp_check})
  set_tests_properties(apps.train_pendulum.tiny_run apps.train_pendulum.bad_flag apps.train_pendulum.bad_value apps.train_pendulum.bad_enum
                       apps.train_pendulum.bad_json_key apps.train_pendulum.bad_json_type PROPERTIES TIMEOUT 300)
endif()

# The model-fitting experiment (paper Figs. 1-2) with a tiny budget, and a bad flag.
if(PGGPM_BUILD_APPS)
  add_test(NAME apps.fit_pendulum_model.tiny_run
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:fit_pendulum_model>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/fit_pendulum_model_out -P ${CMAKE_CURRENT_SOURCE_DIR}/check_fit_pendulum_model.cmake)
  set_tests_properties(apps.fit_pendulum_model.tiny_run PROPERTIES TIMEOUT 300)
endif()
