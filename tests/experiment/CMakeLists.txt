# SPDX-License-Identifier: MIT
# The experiment layer (include/pggpm/experiment/), tested without the apps.
pggpm_add_test(test_experiment test_seeds.cpp test_tidy_csv.cpp test_summary.cpp test_job_runner.cpp
               test_progress.cpp test_run_directory.cpp test_size_limits.cpp)
target_link_libraries(test_experiment PRIVATE pggpm::experiment)
# experiment::run itself, on a tiny Pendulum experiment and on the guide's own plant.
pggpm_add_test(test_experiment_run test_run.cpp test_own_plant.cpp)
target_link_libraries(test_experiment_run PRIVATE pggpm::experiment)
