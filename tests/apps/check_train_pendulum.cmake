# SPDX-License-Identifier: MIT
# ctest driver for the train_pendulum app (cmake -P). Modes:
#   -DMODE=run  -DEXE=... -DOUT=...   a tiny-budget default comparison (pggpm, ddpg and
#               ddpg_r10, DDPG at PGGPM's ten updates per real step); checks that episodes.csv,
#               config.json and summary.json exist, the CSV header is the tidy header,
#               that there is one row per (algorithm, seed, episode) with each algorithm's
#               update count and a hanging-start return, both ratios in summary.json, and that config.json
#               is accepted back as --config (and reproduces the CSV bytes but wall_seconds,
#               and every policies/<algo>-seed<N>.pggpm record byte for byte)
#   -DMODE=lander -DEXE=... -DOUT=...
#               --env lunar_lander with a 600-step budget: pggpm and ddpg only (at one update
#               per real step DDPG at PGGPM's ratio is DDPG), each run ends after the
#               episode that reaches 600 steps, evaluations only where the steps passed a
#               multiple of 300, no hanging-start column, steps to the threshold in
#               summary.json, and config.json reproduces the CSV; with TD3's options the
#               model-free rows are labelled td3
#   -DMODE=fail -DEXE=... -DOUT=... -DARGS="a;b" -DEXPECT=text
#               must exit non-zero, print EXPECT on stderr and write no outputs
#   -DMODE=resume -DEXE=... -DOUT=...
#               an uninterrupted run against one SIGKILLed twice right after a checkpoint
#               and resumed, and one stopped by SIGINT (exit 130) and resumed, and ones
#               killed during their first write (config.json) and rerun or resumed: the CSV
#               (without wall_seconds), the policies and summary.json (without its wall
#               times) must be byte-identical
#   -DMODE=old_checkpoint -DEXE=... -DOUT=... -DREF=<data/reference/records/train_pendulum>
#               the checkpoints an earlier commit wrote (REF/interrupted, README.md there)
#               resume to the results of its uninterrupted run (REF/full): bit for bit
#               where the same flags' uninterrupted run reproduces REF/full, elsewhere
#               (another CPU's -march=native) the checkpointed rows and the counts
#   -DMODE=compare -DA=<dir> -DB=<dir>
#               the two run directories hold the same results (as in resume; used by
#               tools/soak_resume.sh)
#   -DMODE=directory -DEXE=... -DOUT=... -DFLOCK=... [-DFIT=<fit_pendulum_model>]
#               the run directory's rules: a directory locked by another process is
#               refused (flock(1) holds the lock), a non-empty one is refused without
#               --resume / --overwrite, --resume of another configuration is refused,
#               --overwrite removes the previous run's outputs and replaces a planted
#               symbolic link without writing through it, a failing run is reported by
#               name while the others finish and are kept (exit 3)
cmake_minimum_required(VERSION 3.25)
set(small --actor_hidden 16 --critic_hidden 16 --batch_size 16 --eval_episodes 2 --warmup_steps 50
          --model_buffer_size 100 --rollout_batch 16 --transition_budget 40 --reward_budget 40 --plot false)
set(tiny --seeds 0,3 --episodes 2 ${small} --jobs 2)

function(strip_wall in out)  # drops the last (wall_seconds) column
  string(REGEX REPLACE ",[^,\n]*\n" "\n" s "${in}")
  set(${out} "${s}" PARENT_SCOPE)
endfunction()

# The columns of episodes.csv that do not depend on the arithmetic: algorithm, seed,
# episode, env_steps and updates, a line per row.
function(counts csv out)
  string(REPLACE "\n" ";" lines "${csv}")
  list(GET lines 0 header)
  string(REPLACE "," ";" header "${header}")
  list(FIND header updates u)
  set(s "")
  foreach(line ${lines})
    string(REPLACE "," ";" f "${line}")
    list(GET f 0 1 2 3 ${u} c)
    string(APPEND s "${c}\n")
  endforeach()
  set(${out} "${s}" PARENT_SCOPE)
endfunction()

# Runs EXE with `args` (and optional environment assignments `env`), into rc/stdout/stderr.
function(run_tp rc_var err_var)
  cmake_parse_arguments(P "" "" "ENV;ARGS" ${ARGN})
  execute_process(COMMAND ${CMAKE_COMMAND} -E env ${P_ENV} "${EXE}" ${P_ARGS}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  set(${rc_var} "${rc}" PARENT_SCOPE)
  set(${err_var} "${stderr}" PARENT_SCOPE)
endfunction()

# summary.json without its wall-clock fields and its thread count.
function(summary_without_wall file out)
  file(READ "${file}" j)
  string(JSON j REMOVE "${j}" total_wall_seconds)
  string(JSON j REMOVE "${j}" jobs)
  string(JSON n LENGTH "${j}" algorithms)
  math(EXPR last "${n} - 1")
  foreach(a RANGE ${last})
    string(JSON j REMOVE "${j}" algorithms ${a} wall_seconds_to_threshold)
    string(JSON m LENGTH "${j}" algorithms ${a} per_seed)
    math(EXPR mlast "${m} - 1")
    foreach(k RANGE ${mlast})
      string(JSON j REMOVE "${j}" algorithms ${a} per_seed ${k} wall_seconds)
      string(JSON j REMOVE "${j}" algorithms ${a} per_seed ${k} wall_seconds_to_threshold)
    endforeach()
  endforeach()
  set(${out} "${j}" PARENT_SCOPE)
endfunction()

# The two run directories hold the same results (CSV but wall_seconds, policies, summary).
function(expect_same_results a b why)
  file(READ "${a}/episodes.csv" ca)
  file(READ "${b}/episodes.csv" cb)
  strip_wall("${ca}" ca)
  strip_wall("${cb}" cb)
  if(NOT ca STREQUAL cb)
    message(FATAL_ERROR "${why}: episodes.csv differs (without wall_seconds) between ${a} and ${b}")
  endif()
  file(GLOB pa RELATIVE "${a}/policies" "${a}/policies/*.pggpm")
  file(GLOB pb RELATIVE "${b}/policies" "${b}/policies/*.pggpm")
  if(NOT pa STREQUAL pb OR pa STREQUAL "")
    message(FATAL_ERROR "${why}: policies differ: '${pa}' against '${pb}'")
  endif()
  foreach(p ${pa})
    file(SHA256 "${a}/policies/${p}" ha)
    file(SHA256 "${b}/policies/${p}" hb)
    if(NOT ha STREQUAL hb)
      message(FATAL_ERROR "${why}: policies/${p} differs")
    endif()
  endforeach()
  summary_without_wall("${a}/summary.json" sa)
  summary_without_wall("${b}/summary.json" sb)
  if(NOT sa STREQUAL sb)
    message(FATAL_ERROR "${why}: summary.json differs (without wall times):\n${sa}\n${sb}")
  endif()
endfunction()

# Runs EXE with ARGN into `dir`, which must succeed with the results of "${OUT}/full".
function(expect_completes dir why)
  run_tp(rc err ARGS ${ARGN} --out "${dir}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${why} failed (${rc}):\n${err}")
  endif()
  expect_same_results("${OUT}/full" "${dir}" "${why}")
endfunction()

include("${CMAKE_CURRENT_LIST_DIR}/expect_failure.cmake")

if(MODE STREQUAL "run")
  file(REMOVE_RECURSE "${OUT}")
  execute_process(COMMAND "${EXE}" ${tiny} --out "${OUT}/a"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "train_pendulum failed (${rc}):\n${stdout}\n${stderr}")
  endif()
  foreach(f episodes.csv config.json summary.json)
    if(NOT EXISTS "${OUT}/a/${f}")
      message(FATAL_ERROR "train_pendulum left no ${f} in ${OUT}/a")
    endif()
  endforeach()
  if(NOT stdout MATCHES "algorithm +upd/step +seeds +reached" OR NOT stdout MATCHES "\nddpg " OR
     NOT stdout MATCHES "\nddpg_r10 " OR NOT stdout MATCHES "\npggpm " OR
     NOT stdout MATCHES "pggpm / ddpg: " OR NOT stdout MATCHES "pggpm / ddpg_r10: ")
    message(FATAL_ERROR "no summary table with the three algorithms and both ratios on stdout:\n${stdout}")
  endif()
  file(READ "${OUT}/a/summary.json" sj)
  string(JSON r1 ERROR_VARIABLE e1 GET "${sj}" ratios pggpm_over_ddpg)
  string(JSON r2 ERROR_VARIABLE e2 GET "${sj}" ratios pggpm_over_ddpg_r10)
  if(e1 OR e2)
    message(FATAL_ERROR "summary.json has no ratios to both DDPG rows:\n${sj}")
  endif()
  file(STRINGS "${OUT}/a/episodes.csv" lines)
  list(LENGTH lines n)
  if(NOT n EQUAL 13)  # header + 3 algorithms × 2 seeds × 2 episodes
    message(FATAL_ERROR "episodes.csv has ${n} lines, expected 13")
  endif()
  list(GET lines 0 header)
  set(expected "algorithm,seed,episode,env_steps,imaginary_samples,transition_basis,reward_basis,train_return,eval_mean,eval_std,eval_hanging,critic_loss,actor_loss,updates,model_observation_mse,model_reward_mse,wall_seconds")
  if(NOT header STREQUAL expected)
    message(FATAL_ERROR "episodes.csv header:\n${header}\nexpected\n${expected}")
  endif()
  set(keys "")
  foreach(i RANGE 1 12)
    list(GET lines ${i} row)
    string(REPLACE "," ";" fields "${row}")
    list(GET fields 10 hanging)
    list(GET fields 13 updates)
    string(REGEX MATCH "^([a-z0-9_]+),([0-9]+),([0-9]+),([0-9]+),([0-9]+)," m "${row}")
    list(APPEND keys "${CMAKE_MATCH_1}/${CMAKE_MATCH_2}/${CMAKE_MATCH_3}")
    if(NOT hanging MATCHES "^-[0-9.e+-]+$")
      message(FATAL_ERROR "no hanging-start return (column eval_hanging): ${row}")
    endif()
    # 150 learning steps per episode after 50 warm-up steps: DDPG one update each, DDPG
    # at PGGPM's ratio ten, PGGPM one before its first model (episode 1) and ten after.
    set(want "")
    if(CMAKE_MATCH_1 STREQUAL "ddpg")
      math(EXPR want "150 + 200 * (${CMAKE_MATCH_3} - 1)")
    elseif(CMAKE_MATCH_1 STREQUAL "ddpg_r10")
      math(EXPR want "10 * (150 + 200 * (${CMAKE_MATCH_3} - 1))")
    elseif(CMAKE_MATCH_3 STREQUAL "2")
      set(want 2150)
    endif()
    if(NOT want STREQUAL "" AND NOT updates STREQUAL want)
      message(FATAL_ERROR "${CMAKE_MATCH_1} episode ${CMAKE_MATCH_3}: ${updates} updates, expected ${want}: ${row}")
    endif()
    if(CMAKE_MATCH_1 STREQUAL "pggpm" AND CMAKE_MATCH_3 STREQUAL "2" AND NOT CMAKE_MATCH_5 STREQUAL "3200")
      message(FATAL_ERROR "pggpm episode 2 should have 200 x 16 imaginary samples: ${row}")
    endif()
    if(CMAKE_MATCH_1 MATCHES "^ddpg" AND NOT CMAKE_MATCH_5 STREQUAL "0")
      message(FATAL_ERROR "ddpg has imaginary samples: ${row}")
    endif()
  endforeach()
  string(REPLACE ";" " " keys "${keys}")
  if(NOT keys STREQUAL "ddpg/0/1 ddpg/0/2 ddpg/3/1 ddpg/3/2 ddpg_r10/0/1 ddpg_r10/0/2 ddpg_r10/3/1 ddpg_r10/3/2 pggpm/0/1 pggpm/0/2 pggpm/3/1 pggpm/3/2")
    message(FATAL_ERROR "episodes.csv rows: ${keys}")
  endif()
  # The resolved config reproduces the run (one job this time): same bytes but wall_seconds.
  execute_process(COMMAND "${EXE}" --config "${OUT}/a/config.json" --jobs 1 --plot false --out "${OUT}/b"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "train_pendulum --config <its own config.json> failed (${rc}):\n${stderr}")
  endif()
  file(READ "${OUT}/a/episodes.csv" a)
  file(READ "${OUT}/b/episodes.csv" b)
  strip_wall("${a}" a)
  strip_wall("${b}" b)
  if(NOT a STREQUAL b)
    message(FATAL_ERROR "the same config and seeds gave different CSVs with --jobs 2 and --jobs 1")
  endif()
  # Each run's final actor, frozen: a pggpm policy record, the same bytes on the rerun.
  foreach(run pggpm-seed0 pggpm-seed3 ddpg-seed0 ddpg-seed3 ddpg_r10-seed0 ddpg_r10-seed3)
    foreach(dir a b)
      if(NOT EXISTS "${OUT}/${dir}/policies/${run}.pggpm")
        message(FATAL_ERROR "missing ${OUT}/${dir}/policies/${run}.pggpm")
      endif()
    endforeach()
    file(READ "${OUT}/a/policies/${run}.pggpm" head LIMIT 12 HEX)
    if(NOT head MATCHES "504f4c49$")  # the record's type tag, "POLI"
      message(FATAL_ERROR "policies/${run}.pggpm is not a policy record (header ${head})")
    endif()
    file(SHA256 "${OUT}/a/policies/${run}.pggpm" ha)
    file(SHA256 "${OUT}/b/policies/${run}.pggpm" hb)
    if(NOT ha STREQUAL hb)
      message(FATAL_ERROR "policies/${run}.pggpm differs between --jobs 2 and --jobs 1")
    endif()
  endforeach()
elseif(MODE STREQUAL "mountain_car")
  # rl::mountain_car_config() through the tool: its scaling bounds survive the flags (they
  # are list-valued settings), the summary uses its threshold of 90.
  file(REMOVE_RECURSE "${OUT}")
  execute_process(COMMAND "${EXE}" --env mountain_car --seeds 0 --steps 2200 --algo both --actor_hidden 16
                          --critic_hidden 16 --batch_size 16 --eval_episodes 1 --rollout_batch 8 --transition_budget 40
                          --reward_budget 40 --hyperparameter_subset 40 --plot false --out "${OUT}/a"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "train_pendulum --env mountain_car failed (${rc}):\n${stdout}\n${stderr}")
  endif()
  file(READ "${OUT}/a/config.json" cj)
  string(JSON env GET "${cj}" env)
  string(JSON low GET "${cj}" model_input_low)
  string(JSON nlow LENGTH "${cj}" model_input_low)
  if(NOT env STREQUAL "mountain_car" OR NOT nlow EQUAL 3)
    message(FATAL_ERROR "config.json: env '${env}', model_input_low ${low} (expected the preset's 3 bounds)")
  endif()
  file(READ "${OUT}/a/summary.json" sj)
  string(JSON t GET "${sj}" threshold)
  if(NOT t EQUAL 90)
    message(FATAL_ERROR "summary.json: threshold ${t} (expected the mountain car's 90)")
  endif()
  file(STRINGS "${OUT}/a/episodes.csv" lines REGEX "^pggpm,0,")
  if(NOT lines)
    message(FATAL_ERROR "episodes.csv has no pggpm rows")
  endif()
elseif(MODE STREQUAL "lander")
  file(REMOVE_RECURSE "${OUT}")
  set(lander --env lunar_lander --seeds 1 --steps 600 --warmup_steps 200 --eval_interval_steps 300
             --actor_hidden 16 --critic_hidden 16 --batch_size 16 --eval_episodes 1 --model_buffer_size 100
             --rollout_batch 8 --transition_budget 40 --reward_budget 40 --hyperparameter_subset 40 --plot false
             --jobs 2)
  execute_process(COMMAND "${EXE}" ${lander} --out "${OUT}/a" RESULT_VARIABLE rc OUTPUT_VARIABLE stdout
                  ERROR_VARIABLE stderr)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "train_pendulum --env lunar_lander failed (${rc}):\n${stdout}\n${stderr}")
  endif()
  if(NOT stdout MATCHES "\nddpg " OR NOT stdout MATCHES "\npggpm " OR stdout MATCHES "ddpg_r1")
    message(FATAL_ERROR "the lander's summary should have pggpm and ddpg rows only:\n${stdout}")
  endif()
  file(READ "${OUT}/a/config.json" cj)
  string(JSON env GET "${cj}" env)
  if(NOT env STREQUAL "lunar_lander")
    message(FATAL_ERROR "config.json says env '${env}'")
  endif()
  file(READ "${OUT}/a/summary.json" sj)
  string(JSON t GET "${sj}" threshold)
  string(JSON steps ERROR_VARIABLE e GET "${sj}" algorithms 0 steps_to_threshold median)
  if(NOT t EQUAL 200 OR e)
    message(FATAL_ERROR "summary.json: threshold ${t} (expected the lander's 200), steps_to_threshold ${e}")
  endif()
  file(STRINGS "${OUT}/a/episodes.csv" lines)
  list(LENGTH lines n)
  math(EXPR last "${n} - 1")
  set(seen "")
  set(previous_steps 0)
  set(previous_algo "")
  foreach(i RANGE 1 ${last})
    list(GET lines ${i} row)
    string(REPLACE "," ";" f "${row}")
    list(GET f 0 algo)
    list(GET f 3 env_steps)
    list(GET f 8 eval_mean)
    list(GET f 10 hanging)
    if(NOT algo STREQUAL previous_algo)
      set(previous_steps 0)
      set(previous_algo "${algo}")
    endif()
    if(NOT hanging STREQUAL "nan")
      message(FATAL_ERROR "the lander has no hanging start, yet: ${row}")
    endif()
    math(EXPR before "${previous_steps} / 300")
    math(EXPR after "${env_steps} / 300")
    if(before EQUAL after AND NOT eval_mean STREQUAL "nan")
      message(FATAL_ERROR "evaluated without passing a multiple of 300 steps: ${row}")
    endif()
    if(NOT before EQUAL after AND eval_mean STREQUAL "nan")
      message(FATAL_ERROR "not evaluated although a multiple of 300 steps passed: ${row}")
    endif()
    if(previous_steps GREATER_EQUAL 600)
      message(FATAL_ERROR "an episode after the 600-step budget was used up: ${row}")
    endif()
    set(previous_steps ${env_steps})
    list(APPEND seen ${algo})
  endforeach()
  list(REMOVE_DUPLICATES seen)
  if(NOT seen STREQUAL "ddpg;pggpm")
    message(FATAL_ERROR "episodes.csv algorithms: ${seen}")
  endif()
  execute_process(COMMAND "${EXE}" --config "${OUT}/a/config.json" --jobs 1 --plot false --out "${OUT}/b"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "train_pendulum --config <the lander's config.json> failed (${rc}):\n${stderr}")
  endif()
  expect_same_results("${OUT}/a" "${OUT}/b" "the lander's config.json, --jobs 1")
  # An agent with TD3's options is labelled td3.
  execute_process(COMMAND "${EXE}" ${lander} --algo ddpg --twin_critics true --policy_delay 2 --out "${OUT}/td3"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  file(GLOB td3_runs RELATIVE "${OUT}/td3/runs" "${OUT}/td3/runs/*.csv")
  if(NOT rc EQUAL 0 OR NOT td3_runs STREQUAL "td3-seed1.csv" OR NOT stdout MATCHES "\ntd3 ")
    message(FATAL_ERROR "--twin_critics true should give td3 rows (${rc}, runs '${td3_runs}'):\n${stdout}\n${stderr}")
  endif()
elseif(MODE STREQUAL "fail")
  file(REMOVE_RECURSE "${OUT}")
  execute_process(COMMAND "${EXE}" ${ARGS} ${tiny} --out "${OUT}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(rc EQUAL 0)
    message(FATAL_ERROR "train_pendulum ${ARGS} exited 0")
  endif()
  string(FIND "${stderr}" "${EXPECT}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "train_pendulum ${ARGS}: stderr does not name '${EXPECT}':\n${stderr}")
  endif()
  if(EXISTS "${OUT}/episodes.csv" OR EXISTS "${OUT}/config.json" OR EXISTS "${OUT}/policies")
    message(FATAL_ERROR "train_pendulum ${ARGS} failed but wrote outputs in ${OUT}")
  endif()
elseif(MODE STREQUAL "resume")
  file(REMOVE_RECURSE "${OUT}")
  set(r ${small} --seeds 0,3 --episodes 4 --algo both)
  run_tp(rc err ARGS ${r} --jobs 2 --out "${OUT}/full")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the uninterrupted run failed (${rc}):\n${err}")
  endif()
  # SIGKILL right after the 3rd checkpoint written, then (resumed) after the 2nd, then resume to the end.
  run_tp(rc err ENV PGGPM_TEST_KILL_AFTER_CHECKPOINT=3 ARGS ${r} --jobs 2 --checkpoint_every 1 --out "${OUT}/killed")
  if(rc EQUAL 0 OR NOT EXISTS "${OUT}/killed/checkpoints")
    message(FATAL_ERROR "the run to kill was not killed (exit ${rc}):\n${err}")
  endif()
  file(GLOB ck "${OUT}/killed/checkpoints/*.ckpt")
  if(ck STREQUAL "")
    message(FATAL_ERROR "the killed run left no checkpoint")
  endif()
  # A writer killed between creating and renaming its temporary file leaves it behind
  # (with --jobs 2 the kill can land there): --resume removes it.
  file(WRITE "${OUT}/killed/checkpoints/pggpm-seed3.ckpt.tmp.999999.1" "half a checkpoint")
  run_tp(rc err ENV PGGPM_TEST_KILL_AFTER_CHECKPOINT=2 ARGS ${r} --jobs 2 --checkpoint_every 1 --resume --out "${OUT}/killed")
  if(rc EQUAL 0)
    message(FATAL_ERROR "the resumed run to kill again was not killed:\n${err}")
  endif()
  run_tp(rc err ARGS ${r} --jobs 2 --checkpoint_every 1 --resume --out "${OUT}/killed")
  if(NOT rc EQUAL 0 OR NOT err MATCHES "resumed after episode")
    message(FATAL_ERROR "--resume after SIGKILL failed or resumed nothing (${rc}):\n${err}")
  endif()
  expect_same_results("${OUT}/full" "${OUT}/killed" "SIGKILL + --resume")
  file(GLOB ck "${OUT}/killed/checkpoints/*")
  if(NOT ck STREQUAL "")
    message(FATAL_ERROR "finished runs left checkpoints: ${ck}")
  endif()
  # A kill between a run's policy and the removal of its checkpoint leaves the checkpoint
  # of a finished run (with --jobs 2 the kill can land there): --resume removes it.
  file(WRITE "${OUT}/killed/checkpoints/ddpg-seed0.ckpt" "a finished run's checkpoint")
  run_tp(rc err ARGS ${r} --jobs 2 --checkpoint_every 1 --resume --out "${OUT}/killed")
  if(NOT rc EQUAL 0 OR NOT err MATCHES "already done" OR EXISTS "${OUT}/killed/checkpoints/ddpg-seed0.ckpt")
    message(FATAL_ERROR "--resume of finished runs failed or kept a stale checkpoint (${rc}):\n${err}")
  endif()
  expect_same_results("${OUT}/full" "${OUT}/killed" "--resume of finished runs")
  # SIGINT after the 2nd episode (one job): the episode ends, every run checkpoints, exit 130.
  run_tp(rc err ENV PGGPM_TEST_SIGINT_AFTER_EPISODE=2 ARGS ${r} --jobs 1 --out "${OUT}/sigint")
  expect_failure("${rc}" "${err}" 130 "interrupted" "SIGINT")
  if(NOT EXISTS "${OUT}/sigint/checkpoints/pggpm-seed0.ckpt" OR EXISTS "${OUT}/sigint/episodes.csv")
    message(FATAL_ERROR "SIGINT: no checkpoint of the interrupted run, or merged results of an unfinished run")
  endif()
  expect_completes("${OUT}/sigint" "SIGINT + --resume" ${r} --jobs 1 --resume)
  # The first write: a kill before config.json is renamed into place leaves only its
  # temporary file; a plain run and --resume both start afresh in it.
  foreach(how plain resume)
    file(WRITE "${OUT}/first_${how}/config.json.tmp.999999.1" "{\"half a con")
    set(extra)
    if(how STREQUAL "resume")
      set(extra --resume)
    endif()
    expect_completes("${OUT}/first_${how}" "kill during the first write + ${how} run" ${r} --jobs 2 ${extra})
  endforeach()
  # SIGKILL right after config.json is in place (before the folders): --resume completes it.
  run_tp(rc err ENV PGGPM_TEST_KILL_AFTER_CONFIG=1 ARGS ${r} --jobs 2 --out "${OUT}/first_killed")
  if(rc EQUAL 0 OR NOT EXISTS "${OUT}/first_killed/config.json")
    message(FATAL_ERROR "the run to kill after its config.json was not killed there (exit ${rc}):\n${err}")
  endif()
  expect_completes("${OUT}/first_killed" "SIGKILL after config.json + --resume" ${r} --jobs 2 --resume)
elseif(MODE STREQUAL "old_checkpoint")
  # The flags data/reference/records/README.md recorded both directories with.
  set(r --actor_hidden 16 --critic_hidden 16 --batch_size 16 --eval_episodes 2 --warmup_steps 50
        --model_buffer_size 100 --rollout_batch 16 --transition_budget 40 --reward_budget 40
        --imaginary_capacity 1000 --plot false --seeds 0 --episodes 4 --algo both)
  file(REMOVE_RECURSE "${OUT}")
  file(MAKE_DIRECTORY "${OUT}")
  file(COPY "${REF}/interrupted" DESTINATION "${OUT}")
  run_tp(rc err ARGS ${r} --jobs 2 --resume --out "${OUT}/interrupted")
  if(NOT rc EQUAL 0 OR NOT err MATCHES "resumed after episode")
    message(FATAL_ERROR "--resume from the earlier commit's checkpoints failed or resumed nothing (${rc}):\n${err}")
  endif()
  # Bit for bit only where this build computes what the recording's did: -march=native code
  # differs between CPUs of one architecture (an AMD and an Intel AVX-512 machine give other
  # PGGPM rows from the same sources), so the same flags' uninterrupted run says which.
  run_tp(rc err ARGS ${r} --jobs 2 --out "${OUT}/here")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the uninterrupted run of the recorded flags failed (${rc}):\n${err}")
  endif()
  file(READ "${REF}/full/episodes.csv" recorded)
  file(READ "${OUT}/here/episodes.csv" here)
  strip_wall("${recorded}" recorded)
  strip_wall("${here}" here)
  if(recorded STREQUAL here)
    expect_same_results("${REF}/full" "${OUT}/interrupted" "--resume from the earlier commit's checkpoints")
  else()
    # Elsewhere: the checkpointed rows are kept as recorded, and the resumed runs have the
    # recorded episodes, steps and updates (tests/io/test_record_fixtures.cpp checks that
    # these checkpoints' every field loads, on any machine).
    file(READ "${OUT}/interrupted/episodes.csv" resumed)
    strip_wall("${resumed}" resumed)
    file(GLOB kept "${REF}/interrupted/runs/*-seed0.csv")
    foreach(csv ${kept})
      get_filename_component(algo "${csv}" NAME)
      string(REPLACE "-seed0.csv" "" algo "${algo}")
      file(STRINGS "${csv}" lines)
      list(LENGTH lines n)
      math(EXPR n "${n} - 1")  # the episodes in the checkpoint: a row each, after the header
      foreach(episode RANGE 1 ${n})
        string(REGEX MATCH "\n${algo},0,${episode},[^\n]*\n" row "\n${recorded}")
        string(FIND "${resumed}" "${row}" at)
        if(row STREQUAL "" OR at EQUAL -1)
          message(FATAL_ERROR "--resume from the earlier commit's checkpoints: ${algo}'s episode ${episode} is not "
                              "the recorded row")
        endif()
      endforeach()
    endforeach()
    counts("${recorded}" want)
    counts("${resumed}" got)
    if(NOT want STREQUAL got)
      message(FATAL_ERROR "--resume from the earlier commit's checkpoints: episodes, steps or updates differ from "
                          "the recording's:\n${got}\nagainst\n${want}")
    endif()
    message(STATUS "this machine's arithmetic is not the recording's (-march=native): the checkpointed rows and "
                   "the counts compared, not every value")
  endif()
elseif(MODE STREQUAL "compare")
  expect_same_results("${A}" "${B}" "${A} against ${B}")
elseif(MODE STREQUAL "directory")
  file(REMOVE_RECURSE "${OUT}")
  set(r ${small} --episodes 1 --algo ddpg --seeds 0)
  # An empty --out is refused, not taken as the file system root.
  execute_process(COMMAND "${EXE}" ${r} --out "" RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE err)
  expect_failure("${rc}" "${err}" 2 "--out is empty" "--out ''")
  if(FIT)
    execute_process(COMMAND "${FIT}" --out "" RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE err)
    expect_failure("${rc}" "${err}" 2 "--out is empty" "fit_pendulum_model --out ''")
  endif()
  # Another process holds the directory.
  file(MAKE_DIRECTORY "${OUT}/locked")
  execute_process(COMMAND "${FLOCK}" "${OUT}/locked" "${EXE}" ${r} --out "${OUT}/locked"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE err)
  expect_failure("${rc}" "${err}" 2 "is in use by another process" "a locked directory")
  # A finished run: a second run into it is refused, --resume of it is a no-op that keeps it.
  run_tp(rc err ARGS ${r} --out "${OUT}/d")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "tiny run failed (${rc}):\n${err}")
  endif()
  file(SHA256 "${OUT}/d/policies/ddpg-seed0.pggpm" before)
  run_tp(rc err ARGS ${r} --out "${OUT}/d")
  expect_failure("${rc}" "${err}" 2 "is not empty" "a non-empty directory")
  run_tp(rc err ARGS ${r} --horizon 3 --resume --out "${OUT}/d")
  expect_failure("${rc}" "${err}" 2 "'horizon' is 20 there, 3 now" "--resume of another configuration")
  run_tp(rc err ARGS ${r} --resume --out "${OUT}/d")
  if(NOT rc EQUAL 0 OR NOT err MATCHES "already done")
    message(FATAL_ERROR "--resume of a finished run (${rc}):\n${err}")
  endif()
  file(WRITE "${OUT}/d/notes.txt" "mine\n")
  run_tp(rc err ARGS ${r} --overwrite --out "${OUT}/d")
  expect_failure("${rc}" "${err}" 2 "holds 'notes.txt'" "--overwrite of a foreign file")
  file(REMOVE "${OUT}/d/notes.txt")
  # --overwrite: the old outputs go (a stale policy of another seed, a planted link);
  # the link's target is not written.
  file(WRITE "${OUT}/victim.txt" "precious\n")
  file(REMOVE "${OUT}/d/config.json")
  file(CREATE_LINK "${OUT}/victim.txt" "${OUT}/d/config.json" SYMBOLIC)
  file(RENAME "${OUT}/d/policies/ddpg-seed0.pggpm" "${OUT}/d/policies/ddpg-seed7.pggpm")
  run_tp(rc err ARGS ${r} --overwrite --out "${OUT}/d")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "--overwrite failed (${rc}):\n${err}")
  endif()
  file(READ "${OUT}/victim.txt" v)
  if(NOT v STREQUAL "precious\n" OR IS_SYMLINK "${OUT}/d/config.json" OR EXISTS "${OUT}/d/policies/ddpg-seed7.pggpm")
    message(FATAL_ERROR "--overwrite wrote through a link or kept an old output")
  endif()
  file(SHA256 "${OUT}/d/policies/ddpg-seed0.pggpm" after)
  if(NOT before STREQUAL after)
    message(FATAL_ERROR "the same run into an overwritten directory gave another policy")
  endif()
  # One run diverges (critic learning rate 1e30): it is named with its cause, the other
  # finishes and is kept, exit 3.
  run_tp(rc err ARGS ${small} --episodes 2 --algo ddpg --seeds 0 --critic_learning_rate 1e30 --out "${OUT}/diverge")
  expect_failure("${rc}" "${err}" 3 "run ddpg/seed 0: DDPG diverged at update" "divergence")
  if(err MATCHES "Pendulum::step")
    message(FATAL_ERROR "divergence reported as an environment error:\n${err}")
  endif()
  # One run of two fails: the other finishes and its results are kept.
  run_tp(rc err ENV PGGPM_TEST_FAIL_RUN=ddpg-seed1 ARGS ${small} --episodes 2 --algo ddpg --seeds 0,1 --out "${OUT}/one_fails")
  expect_failure("${rc}" "${err}" 3 "run ddpg/seed 1: failure injected" "one failing run")
  string(FIND "${err}" "1 of 2 runs failed" at)
  file(STRINGS "${OUT}/one_fails/episodes.csv" lines)
  list(LENGTH lines n)
  if(at EQUAL -1 OR NOT n EQUAL 3 OR NOT EXISTS "${OUT}/one_fails/policies/ddpg-seed0.pggpm"
     OR EXISTS "${OUT}/one_fails/policies/ddpg-seed1.pggpm")
    message(FATAL_ERROR "one failing run: the other run's results were not kept (${n} CSV lines):\n${err}")
  endif()
else()
  message(FATAL_ERROR "MODE must be run, fail, resume or directory")
endif()
