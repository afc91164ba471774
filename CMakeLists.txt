cmake_minimum_required(VERSION 3.16)
project(ppos VERSION 0.1.0 LANGUAGES C CXX)

# ---------------------------------------------------------------------------------------------------
# Build settings
# ---------------------------------------------------------------------------------------------------
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Eigen's speed depends on the vector instructions it may use. On x86-64, x86-64-v3 (AVX2 + FMA,
# 2013+ CPUs) is the deliberate default: every x86-64 machine this project runs on has it, and
# results stay bit-identical between machines of that level (every seed's numbers depend on it).
# On any other processor (an ARM robot computer) no -march flag is added: the compiler's default
# for the target. Set PPOS_MARCH to "native", "x86-64-v4", "x86-64" (SSE2 only), "armv8.2-a", ...
# to override; an empty value adds no -march flag (the portable build of scripts/run_tests.sh).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(PPOS_MARCH_DEFAULT "x86-64-v3")
else()
  set(PPOS_MARCH_DEFAULT "")
endif()
set(PPOS_MARCH "${PPOS_MARCH_DEFAULT}" CACHE STRING
  "Value passed to -march for the project's code (empty: no -march flag)")
if(PPOS_MARCH)
  add_compile_options(-march=${PPOS_MARCH})
  message(STATUS "ppos: -march=${PPOS_MARCH} (processor ${CMAKE_SYSTEM_PROCESSOR})")
else()
  message(STATUS "ppos: no -march flag (processor ${CMAKE_SYSTEM_PROCESSOR})")
endif()
# No -ffast-math: it would let the compiler reorder sums, and seeds must reproduce bit for bit.

# Sanitizer builds for CI (scripts/sanitizer_tests.sh): a comma-separated list given to
# -fsanitize, e.g. "address,undefined" or "thread", in a build directory of its own. Every target
# of the project is instrumented; system libraries (roscpp, MuJoCo) are not. A sanitizer report
# aborts the test binary instead of going on (-fno-sanitize-recover), so that it fails the test.
set(PPOS_SANITIZE "" CACHE STRING "Sanitizers for -fsanitize= (empty: none)")
if(PPOS_SANITIZE)
  # -g1: line tables, enough for the reports' stacks to name file and line; full debug
  # information (-g) costs a third more compile time (scripts/sanitizer_tests.sh builds two
  # such trees on every CI run).
  add_compile_options(-fsanitize=${PPOS_SANITIZE} -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=${PPOS_SANITIZE})
endif()

# Warnings are errors on the project's own targets (not on generated or third-party code).
function(ppos_strict_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  if(PPOS_SANITIZE)
    # GCC 12's flow analysis reports libstdc++'s own std::function inside std::regex as "may be
    # used uninitialized" once the code is instrumented at -O1 (a false positive in a system
    # header, seen in training/config_file.cpp); the unsanitized builds keep the warning.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
endfunction()

# ---------------------------------------------------------------------------------------------------
# Dependencies
# ---------------------------------------------------------------------------------------------------
set(PPOS_CATKIN_COMPONENTS
  roscpp std_msgs geometry_msgs rosgraph_msgs tf2_msgs tf2_ros nodelet pluginlib rosbag
  visualization_msgs diagnostic_msgs diagnostic_updater sensor_msgs nav_msgs std_srvs)
find_package(catkin REQUIRED COMPONENTS ${PPOS_CATKIN_COMPONENTS} message_generation)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(mujoco 2.2 REQUIRED)
find_package(Threads REQUIRED)
find_package(benchmark QUIET)
# Boost.Math (header-only, libboost-math-dev): the distributions of the analysis' statistics.
find_package(Boost 1.71 REQUIRED)

add_message_files(FILES
  EnvObservation.msg EnvAction.msg Episode.msg UpdateStats.msg Evaluation.msg RunInfo.msg
  EnvState.msg)
add_service_files(FILES GetAction.srv EnvInfo.srv Reset.srv SaveCheckpoint.srv)
# The Python package ppos (src/ppos: ppos.sweep), set up by setup.py. Before generate_messages():
# catkin then makes devel space's ppos/__init__.py a relay that adds src/ppos to the package's
# path, so that `import ppos.msg` (generated there) and `import ppos.sweep` (the source tree) both
# work after `source devel/setup.bash`, and genpy installs no __init__.py of its own.
catkin_python_setup()
generate_messages(DEPENDENCIES std_msgs)

# Sourcing the workspace keeps the master, roslaunch and every node on loopback by default
# (docs/security.md): ROS_HOSTNAME=localhost unless the user set an address, and the
# loopback shim preloaded for the processes that are not the package's.
catkin_add_env_hooks(50.ppos_loopback SHELLS sh DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/env-hooks)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ppos_core ppos_envs ppos_taskfile ppos_evaluation ppos_training ppos_nodes
  CATKIN_DEPENDS ${PPOS_CATKIN_COMPONENTS} message_runtime
  DEPENDS EIGEN3
)

# Where the tasks find their MJCF files when no directory is given (source tree; the install
# rule below copies them, and PPOS_MODEL_DIR in the environment overrides both).
set(PPOS_SOURCE_MODEL_DIR "${PROJECT_SOURCE_DIR}/models")

# ---------------------------------------------------------------------------------------------------
# ppos_core: the ROS-free learning core (Eigen and the standard library only)
# ---------------------------------------------------------------------------------------------------
add_library(ppos_core
  src/core/clip.cpp
  src/core/closest_name.cpp
  src/core/parse_number.cpp
  src/core/number_text.cpp
  src/core/rng.cpp
  src/core/vector_math.cpp
  src/core/small_gemm.cpp
  src/core/thread_team.cpp
  src/core/mlp.cpp
  src/core/gaussian_policy.cpp
  src/core/gae.cpp
  src/core/running_mean_std.cpp
  src/core/reward_scaler.cpp
  src/core/adam.cpp
  src/core/rollout_buffer.cpp
  src/core/episode_rollout_buffer.cpp
  src/core/sample_rollout_buffer.cpp
  src/core/ppo_loss.cpp
  src/core/ppo_config.cpp
  src/core/ppo_agent.cpp
  src/core/checkpoint.cpp
  src/core/durable_file.cpp
  src/core/deterministic_policy.cpp
  src/core/online_trainer.cpp
  src/core/binary_io.cpp
  src/core/linear_quadratic_regulator.cpp
)
# Adam's loop takes square roots: without errno to set, GCC vectorises them (the results are the
# same IEEE square roots).
set_source_files_properties(src/core/adam.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_include_directories(ppos_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ppos_core PUBLIC Eigen3::Eigen Threads::Threads)
target_compile_definitions(ppos_core PUBLIC PPOS_VERSION="${PROJECT_VERSION}")
ppos_strict_warnings(ppos_core)

# ---------------------------------------------------------------------------------------------------
# ppos_cli: the command-line tools' flags and help (CLI11, header-only: libcli11-dev), one way for
# ppos_train, ppos_render, ppos_robustness, ppos_train_lqr and ppos_analyze. Static: it is part of
# whichever library or tool uses it.
# ---------------------------------------------------------------------------------------------------
find_package(CLI11 2.1 CONFIG REQUIRED)
add_library(ppos_cli STATIC src/cli/command_line.cpp)
set_target_properties(ppos_cli PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(ppos_cli PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ppos_cli PUBLIC CLI11::CLI11 PRIVATE ppos_core)
ppos_strict_warnings(ppos_cli)

# ---------------------------------------------------------------------------------------------------
# ppos_envs: the MuJoCo task suite and the environment pool (MuJoCo and the standard library only;
# ppos_core for its "did you mean" of unknown model names)
# ---------------------------------------------------------------------------------------------------
add_library(ppos_envs
  src/envs/mujoco_task.cpp
  src/envs/task_options.cpp
  src/envs/task_registry.cpp
  src/envs/task_description.cpp
  src/envs/task_plan.cpp
  src/envs/described_task.cpp
  src/envs/task_quantity.cpp
  src/envs/observed_joints.cpp
  src/envs/measured_observation.cpp
  src/envs/half_cheetah.cpp
  src/envs/ant.cpp
  src/envs/humanoid.cpp
  src/envs/swimmer.cpp
  src/envs/reacher.cpp
  src/envs/hopper.cpp
  src/envs/walker2d.cpp
  src/envs/inverted_pendulum.cpp
  src/envs/env_pool.cpp
  src/envs/thread_affinity.cpp
)
target_include_directories(ppos_envs PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ppos_envs PUBLIC mujoco::mujoco Threads::Threads PRIVATE ppos_core)
# A task file's rewards are rounded as their source says (no fused multiply-add where the
# compiler finds one), so that they do not depend on the compiler's choices; see task_quantity.hpp.
set_source_files_properties(src/envs/task_quantity.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_compile_definitions(ppos_envs PRIVATE PPOS_SOURCE_MODEL_DIR="${PPOS_SOURCE_MODEL_DIR}"
  PPOS_INSTALL_MODEL_DIR="${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/models")
ppos_strict_warnings(ppos_envs)

# ---------------------------------------------------------------------------------------------------
# ppos_taskfile: tasks from YAML files (docs/task_files.md) parsed into envs::TaskDescription, and
# the task registry's loader for them (envs + yaml-cpp; ROS-free). The executables' mains install
# the loader, so that every task name they take may be a task file.
# ---------------------------------------------------------------------------------------------------
find_package(yaml-cpp REQUIRED)
set(PPOS_SOURCE_TASK_DIR "${PROJECT_SOURCE_DIR}/tasks")
add_library(ppos_taskfile
  src/taskfile/yaml_fields.cpp
  src/taskfile/task_file.cpp
  src/taskfile/task_search.cpp
  src/taskfile/task_file_loader.cpp
)
target_include_directories(ppos_taskfile PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ppos_taskfile PUBLIC ppos_envs yaml-cpp PRIVATE ppos_core)
target_compile_definitions(ppos_taskfile PRIVATE PPOS_SOURCE_TASK_DIR="${PPOS_SOURCE_TASK_DIR}"
  PPOS_INSTALL_TASK_DIR="${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/tasks")
ppos_strict_warnings(ppos_taskfile)

# ---------------------------------------------------------------------------------------------------
# ppos_evaluation: deterministic test episodes of a policy (core + envs; ROS-free)
# ---------------------------------------------------------------------------------------------------
add_library(ppos_evaluation src/evaluation/policy_evaluator.cpp)
target_link_libraries(ppos_evaluation PUBLIC ppos_core ppos_envs)
ppos_strict_warnings(ppos_evaluation)

# ---------------------------------------------------------------------------------------------------
# ppos_training: one training run, whoever brings its steps (the trainer node, ppos_train): the
# stream driver (the lockstep protocol, simulators, health, the end of the run), the settings
# table, the schedules, checkpoints, progress log and time breakdown (core + evaluation; ROS-free)
# ---------------------------------------------------------------------------------------------------
add_library(ppos_training
  src/training/stream_driver.cpp
  src/training/trainer_settings.cpp
  src/training/episode_recording.cpp
  src/training/training_run.cpp
  src/training/progress_file.cpp
  src/training/resume.cpp
  src/training/checkpoint_path.cpp
  src/training/alpha_setting.cpp
  src/training/env_pool_stream.cpp
  src/training/config_file.cpp
  src/training/train_command_line.cpp
)
# yaml-cpp reads the config files (config/*.yaml, ppos_train --config) as rosparam does; ppos_cli
# parses ppos_train's flags.
target_link_libraries(ppos_training PUBLIC ppos_core ppos_evaluation PRIVATE yaml-cpp ppos_cli ppos_taskfile)
ppos_strict_warnings(ppos_training)

# ---------------------------------------------------------------------------------------------------
# ppos_nodes: the ROS wrappers (one class per node), their executables and nodelets
# ---------------------------------------------------------------------------------------------------
add_library(ppos_nodes
  src/ros/parameters.cpp
  src/ros/message_conversion.cpp
  src/ros/run_bag.cpp
  src/ros/episode_bag.cpp
  src/ros/launch_end.cpp
  src/ros/simulator_link.cpp
  src/ros/diagnostic_conversion.cpp
  src/ros/body_transforms.cpp
  src/ros/robot_state_messages.cpp
  src/ros/sim_node.cpp
  src/ros/trainer_node.cpp
  src/ros/command_watchdog.cpp
  src/ros/policy_controller.cpp
  src/ros/policy_node.cpp
  src/ros/immediate_callback_queue.cpp
  src/ros/robot_markers.cpp
  src/ros/loopback_guard.cpp
)
target_include_directories(ppos_nodes PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# catkin's include directories are system ones: their headers are not ours to warn about.
target_include_directories(ppos_nodes SYSTEM PUBLIC ${catkin_INCLUDE_DIRS} ${CATKIN_DEVEL_PREFIX}/include)
target_link_libraries(ppos_nodes PUBLIC ppos_core ppos_envs ppos_taskfile ppos_evaluation ppos_training ${catkin_LIBRARIES})
add_dependencies(ppos_nodes ${PROJECT_NAME}_generate_messages_cpp)
ppos_strict_warnings(ppos_nodes)

# The node executables carry the loopback bind() themselves (an executable's definition of a
# libc function comes first for every library of the process, xmlrpcpp's included): no preload
# they could lose. Exported explicitly, so that the libraries see it.
foreach(node sim trainer policy)
  add_executable(ppos_${node} src/ros/${node}_main.cpp src/net/loopback_bind.cpp)
  target_link_libraries(ppos_${node} ppos_nodes ${CMAKE_DL_LIBS})
  target_link_options(ppos_${node} PRIVATE "LINKER:--export-dynamic-symbol=bind")
  ppos_strict_warnings(ppos_${node})
endforeach()

# One training in one process: an in-process EnvPool, the node's TrainingRun, the same bag.
add_executable(ppos_train src/apps/train_main.cpp)
target_link_libraries(ppos_train ppos_nodes)
target_compile_definitions(ppos_train PRIVATE PPOS_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  PPOS_INSTALL_CONFIG_DIR="${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/config")
ppos_strict_warnings(ppos_train)

add_library(ppos_nodelets src/ros/nodelets.cpp)
target_link_libraries(ppos_nodelets ppos_nodes)
ppos_strict_warnings(ppos_nodelets)

# ppos_loopback_bind: preloaded by the launch files (LD_PRELOAD) so that roscpp's XML-RPC server
# listens on loopback, like its TCPROS listener, when ROS_HOSTNAME/ROS_IP say loopback (see the file).
add_library(ppos_loopback_bind SHARED src/net/loopback_bind.cpp)
target_include_directories(ppos_loopback_bind PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(ppos_loopback_bind PRIVATE ${CMAKE_DL_LIBS})
ppos_strict_warnings(ppos_loopback_bind)

# ---------------------------------------------------------------------------------------------------
# ppos_analysis and ppos_analyze: Table 1, curves and figures from training bags. bag_reader and
# bag_recovery read the bags; the statistics and aggregation work on the message structs.
# ---------------------------------------------------------------------------------------------------
add_library(ppos_analysis
  src/analysis/training_returns.cpp
  src/analysis/run_record.cpp
  src/analysis/run_grouping.cpp
  src/analysis/seed_statistics.cpp
  src/analysis/bootstrap.cpp
  src/analysis/output_files.cpp
  src/analysis/table1.cpp
  src/analysis/table1_readings.cpp
  src/analysis/method_comparison.cpp
  src/analysis/paired_tests.cpp
  src/analysis/claims.cpp
  src/analysis/curves.cpp
  src/analysis/message_definition.cpp
  src/analysis/message_decoder.cpp
  src/analysis/bag_recovery.cpp
  src/analysis/bag_reader.cpp
  src/analysis/progress_reader.cpp
  src/analysis/first_test_episodes.cpp
  src/analysis/gnuplot_figures.cpp
  src/analysis/analysis_options.cpp
  src/analysis/analysis_pipeline.cpp
)
target_include_directories(ppos_analysis PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(ppos_analysis SYSTEM PUBLIC ${catkin_INCLUDE_DIRS} ${CATKIN_DEVEL_PREFIX}/include)
target_link_libraries(ppos_analysis PUBLIC ${catkin_LIBRARIES} Boost::headers PRIVATE ppos_cli)
add_dependencies(ppos_analysis ${PROJECT_NAME}_generate_messages_cpp)
ppos_strict_warnings(ppos_analysis)

add_executable(ppos_analyze src/analysis/analyze_main.cpp)
target_link_libraries(ppos_analyze ppos_analysis)
ppos_strict_warnings(ppos_analyze)
install(TARGETS ppos_analyze RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # No roscore: the tests write their bags with the rosbag C++ API.
  catkin_add_gtest(test_analysis
    test/analysis/test_main.cpp
    test/analysis/test_seed_statistics.cpp
    test/analysis/test_method_comparison.cpp
    test/analysis/test_table1.cpp
    test/analysis/test_curves.cpp
    test/analysis/test_bag_reader.cpp
    test/analysis/test_pipeline.cpp
    test/analysis/test_gnuplot_figures.cpp
    test/analysis/test_progress_reader.cpp
    test/analysis/test_message_decoder.cpp
    test/analysis/test_training_returns.cpp
    test/analysis/test_bootstrap.cpp
    test/analysis/test_paired_tests.cpp
    test/analysis/test_table1_readings.cpp
    test/analysis/test_claims.cpp
    test/analysis/test_first_test_episodes.cpp
  )
  target_link_libraries(test_analysis ppos_analysis ppos_training)
  # The bags of old message definitions (test/analysis/data/make_old_definition_bags.py).
  target_compile_definitions(test_analysis PRIVATE
    PPOS_ANALYSIS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/test/analysis/data")
  ppos_strict_warnings(test_analysis)
endif()

# A trained policy across a sweep of one randomised parameter of its task file (ROS-free).
add_executable(ppos_robustness src/apps/robustness_main.cpp)
target_link_libraries(ppos_robustness ppos_evaluation ppos_taskfile ppos_cli)
ppos_strict_warnings(ppos_robustness)
install(TARGETS ppos_robustness RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Training demo of the core alone on a linear-quadratic regulator (no simulator, no ROS).
add_executable(ppos_train_lqr src/apps/train_lqr.cpp)
target_link_libraries(ppos_train_lqr ppos_core ppos_cli)
ppos_strict_warnings(ppos_train_lqr)

# ---------------------------------------------------------------------------------------------------
# Benchmarks (binaries that print figures; never run as tests)
# ---------------------------------------------------------------------------------------------------
if(benchmark_FOUND)
  add_executable(ppos_bench_core benchmark/bench_core.cpp)
  target_link_libraries(ppos_bench_core ppos_core benchmark::benchmark)
  ppos_strict_warnings(ppos_bench_core)
  add_executable(ppos_bench_envs benchmark/bench_envs.cpp)
  target_link_libraries(ppos_bench_envs ppos_envs)
  ppos_strict_warnings(ppos_bench_envs)
endif()
# A task file's step against the C++ task's (docs/task_files.md, Speed).
add_executable(ppos_bench_task_files benchmark/bench_task_files.cpp)
target_link_libraries(ppos_bench_task_files ppos_taskfile)
target_compile_definitions(ppos_bench_task_files PRIVATE PPOS_BENCH_TASK_DIR="${PPOS_SOURCE_TASK_DIR}")
ppos_strict_warnings(ppos_bench_task_files)
add_executable(ppos_bench_evaluation benchmark/bench_evaluation.cpp)
target_link_libraries(ppos_bench_evaluation ppos_evaluation)
ppos_strict_warnings(ppos_bench_evaluation)
add_executable(ppos_bench_nodes benchmark/bench_nodes.cpp)
target_link_libraries(ppos_bench_nodes ppos_nodes)
ppos_strict_warnings(ppos_bench_nodes)

# ---------------------------------------------------------------------------------------------------
# Tests: gtest without a roscore (core, envs), rostest through the real nodes (ros)
# ---------------------------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  # catkin_add_gtest links gtest without gtest_main; each suite has its own main().
  catkin_add_gtest(test_core
    test/core/test_main.cpp
    test/core/test_clip.cpp
    test/core/test_mlp.cpp
    test/core/test_gaussian_policy.cpp
    test/core/test_gae.cpp
    test/core/test_normalization.cpp
    test/core/test_adam.cpp
    test/core/test_ppo_loss_gradient.cpp
    test/core/test_checkpoint.cpp
    test/core/test_checkpoint_file_kinds.cpp
    test/core/test_determinism.cpp
    test/core/test_lqr_learning.cpp
    test/core/test_online_trainer.cpp
    test/core/test_episode_tracker.cpp
    test/core/test_ppo_config.cpp
    test/core/test_paper_protocol.cpp
    test/core/test_closest_name.cpp
    test/core/test_episode_rollouts.cpp
    test/core/test_update_threads.cpp
    test/core/test_deterministic_policy.cpp
    test/core/test_multi_block.cpp
    test/core/test_seed_pairing.cpp
    test/core/test_golden_bits.cpp
    test/core/test_number_text.cpp
    test/concurrency/test_spin_until.cpp
  )
  # ppos_envs: test_multi_block learns InvertedPendulum from two in-process pools; test_seed_pairing
  # runs the first rollout of each method on one HalfCheetah pool per seed.
  target_link_libraries(test_core ppos_core ppos_envs)
  target_compile_definitions(test_core PRIVATE PPOS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/test/core/data")
  # The golden hashes are those of one arithmetic: the default build's (Release, -march as on
  # x86-64 by default, no sanitizers). Other flags (a portable build's, -O1 under a sanitizer)
  # contract other multiply-adds and round elsewhere: test_golden_bits skips there.
  if(CMAKE_BUILD_TYPE STREQUAL "Release" AND PPOS_MARCH STREQUAL "x86-64-v3" AND NOT PPOS_SANITIZE)
    target_compile_definitions(test_core PRIVATE PPOS_GOLDEN_ARITHMETIC=1)
  endif()
  ppos_strict_warnings(test_core)

  # The ThreadSanitizer tree's suite (scripts/sanitizer_tests.sh): the files whose tests run
  # threads (ThreadTeam and the update threads, EnvPool's workers, the stream driver's reads
  # from any thread and its background evaluations), so that the instrumented tree compiles 5
  # test files, not the 40 of test_core, test_envs and test_training.
  if(PPOS_SANITIZE MATCHES "thread")
    catkin_add_gtest(test_concurrency test/core/test_main.cpp
      test/concurrency/test_spin_until.cpp test/core/test_update_threads.cpp
      test/envs/test_env_pool.cpp test/training/test_stream_driver.cpp)
    target_link_libraries(test_concurrency ppos_training)
    ppos_strict_warnings(test_concurrency)
  endif()

  # The per-step functions allocate nothing: malloc is replaced by a counter in this binary only.
  catkin_add_gtest(test_hot_path_allocations test/core/test_hot_path_allocations.cpp)
  target_link_libraries(test_hot_path_allocations ppos_core ppos_envs ppos_taskfile)
  target_compile_definitions(test_hot_path_allocations PRIVATE
    PPOS_TEST_TASK_DIR="${PPOS_SOURCE_TASK_DIR}")
  ppos_strict_warnings(test_hot_path_allocations)

  catkin_add_gtest(test_training test/training/test_training_main.cpp
    test/training/test_training_run.cpp test/training/test_stream_driver.cpp
    test/training/test_trainer_settings.cpp test/training/test_config_file.cpp
    test/training/test_train_command_line.cpp)
  target_compile_definitions(test_training PRIVATE PPOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_training ppos_training)
  ppos_strict_warnings(test_training)

  # ppos_train as a process: signals, exit statuses, checkpoints it must not overwrite.
  catkin_add_gtest(test_ppos_train test/apps/test_ppos_train.cpp)
  target_link_libraries(test_ppos_train ppos_core ppos_analysis)  # reads its bags
  target_compile_definitions(test_ppos_train PRIVATE
    PPOS_TRAIN_BINARY="${CATKIN_DEVEL_PREFIX}/lib/ppos/ppos_train"
    PPOS_TEST_TASK_DIR="${PPOS_SOURCE_TASK_DIR}" PPOS_TEST_MODEL_DIR="${PPOS_SOURCE_MODEL_DIR}")
  add_dependencies(test_ppos_train ppos_train)
  ppos_strict_warnings(test_ppos_train)

  catkin_add_gtest(test_envs
    test/envs/test_envs_main.cpp
    test/envs/test_tasks.cpp
    test/envs/test_env_pool.cpp
    test/envs/test_described_task.cpp
    test/envs/test_measured_observation.cpp
  )
  target_link_libraries(test_envs ppos_envs)
  ppos_strict_warnings(test_envs)

  # Task files: the schema's errors, the search path, parity with the C++ tasks, randomisation.
  catkin_add_gtest(test_taskfile
    test/taskfile/test_taskfile_main.cpp
    test/taskfile/test_task_file_parity.cpp
    test/taskfile/test_task_file_errors.cpp
    test/taskfile/test_randomisation.cpp
    test/taskfile/test_measured_task_files.cpp
    test/taskfile/test_episode_parameter_record.cpp
  )
  # ppos_training: the episode parameters recorded along ppos_train's path.
  target_link_libraries(test_taskfile ppos_taskfile ppos_training)
  target_include_directories(test_taskfile PRIVATE ${PROJECT_SOURCE_DIR}/test/envs)  # random actions
  target_compile_definitions(test_taskfile PRIVATE PPOS_TEST_TASK_DIR="${PPOS_SOURCE_TASK_DIR}"
    PPOS_TEST_MODEL_DIR="${PPOS_SOURCE_MODEL_DIR}")
  ppos_strict_warnings(test_taskfile)

  # The ROS wrappers' own pieces, without a roscore.
  # Built from its one source rather than linked to ppos_nodes, so that the TSan build of CI
  # (scripts/sanitizer_tests.sh) compiles neither the nodes nor the messages for it.
  catkin_add_gtest(test_immediate_callback_queue test/ros/test_immediate_callback_queue.cpp
    src/ros/immediate_callback_queue.cpp)
  target_include_directories(test_immediate_callback_queue SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_immediate_callback_queue ppos_envs ${catkin_LIBRARIES})
  ppos_strict_warnings(test_immediate_callback_queue)
  catkin_add_gtest(test_lockstep_stream test/training/test_lockstep_stream.cpp)
  target_include_directories(test_lockstep_stream PRIVATE ${PROJECT_SOURCE_DIR}/include)
  ppos_strict_warnings(test_lockstep_stream)
  catkin_add_gtest(test_message_conversion test/ros/test_message_conversion.cpp)
  target_link_libraries(test_message_conversion ppos_nodes)
  ppos_strict_warnings(test_message_conversion)
  catkin_add_gtest(test_diagnostic_conversion test/ros/test_diagnostic_conversion.cpp)
  target_link_libraries(test_diagnostic_conversion ppos_nodes)
  ppos_strict_warnings(test_diagnostic_conversion)
  catkin_add_gtest(test_parameters test/ros/test_parameters.cpp)
  target_link_libraries(test_parameters ppos_nodes)
  ppos_strict_warnings(test_parameters)
  catkin_add_gtest(test_command_watchdog test/ros/test_command_watchdog.cpp)
  target_link_libraries(test_command_watchdog ppos_nodes)
  ppos_strict_warnings(test_command_watchdog)
  catkin_add_gtest(test_robot_state_messages test/ros/test_robot_state_messages.cpp)
  target_link_libraries(test_robot_state_messages ppos_nodes)
  target_include_directories(test_robot_state_messages PRIVATE ${PROJECT_SOURCE_DIR}/test/envs)
  ppos_strict_warnings(test_robot_state_messages)

  # Through the real nodes: each .test launch file starts its nodes and a gtest node.
  find_package(rostest REQUIRED)
  foreach(suite sim_node trainer trainer_lifecycle resume_restart bag_record launch_files)
    add_rostest_gtest(test_${suite} test/ros/${suite}.test test/ros/test_${suite}.cpp)
    target_link_libraries(test_${suite} ppos_nodes)
    ppos_strict_warnings(test_${suite})
  endforeach()
  add_rostest_gtest(test_diagnostics test/ros/diagnostics.test test/ros/test_diagnostics.cpp)
  target_link_libraries(test_diagnostics ppos_nodes)
  add_dependencies(test_diagnostics ppos_trainer ppos_sim)
  ppos_strict_warnings(test_diagnostics)
  # Several simulators feeding one trainer: one test program, three launch files.
  add_rostest_gtest(test_multi_sim test/ros/two_sims.test test/ros/test_multi_sim.cpp)
  target_link_libraries(test_multi_sim ppos_nodes)
  add_dependencies(test_multi_sim ppos_trainer ppos_sim)
  ppos_strict_warnings(test_multi_sim)
  # Composing (issue 23): two trainings in two namespaces on one master; replay of an episode
  # bag on the simulated timeline, and a training under /use_sim_time.
  add_rostest_gtest(test_namespaces test/ros/namespaces.test test/ros/test_namespaces.cpp)
  target_link_libraries(test_namespaces ppos_nodes)
  add_dependencies(test_namespaces ppos_trainer ppos_sim)
  ppos_strict_warnings(test_namespaces)
  add_rostest_gtest(test_sim_time_replay test/ros/sim_time_replay.test
                    test/ros/test_sim_time_replay.cpp)
  target_link_libraries(test_sim_time_replay ppos_nodes)
  add_dependencies(test_sim_time_replay ppos_trainer ppos_sim)
  ppos_strict_warnings(test_sim_time_replay)
  add_rostest(test/ros/two_sims_respawn.test DEPENDENCIES test_multi_sim)
  add_rostest(test/ros/late_sim.test DEPENDENCIES test_multi_sim)
  # The trainer's `~sims` errors, and resume with any number of simulators (TrainerNode in the
  # test process).
  foreach(suite sims_params multi_sim_resume)
    add_rostest_gtest(test_${suite} test/ros/${suite}.test test/ros/test_${suite}.cpp)
    target_link_libraries(test_${suite} ppos_nodes)
    add_dependencies(test_${suite} ppos_sim)
    ppos_strict_warnings(test_${suite})
  endforeach()
  # The test process is the simulator; the trainer is the node under test.
  add_rostest_gtest(test_lost_actions test/ros/lost_actions.test test/ros/test_lost_actions.cpp)
  target_link_libraries(test_lost_actions ppos_nodes)
  add_dependencies(test_lost_actions ppos_trainer ppos_policy)
  ppos_strict_warnings(test_lost_actions)
  # The trainer's threads: a simulator that never answers a service call stalls no other, and
  # of two trainers answering one simulator the one whose actions it does not take learns
  # nothing from the other's steps (one program, two launch files).
  add_rostest_gtest(test_trainer_threads test/ros/hung_sim.test test/ros/test_trainer_threads.cpp)
  target_link_libraries(test_trainer_threads ppos_nodes)
  add_dependencies(test_trainer_threads ppos_trainer ppos_sim)
  ppos_strict_warnings(test_trainer_threads)
  add_rostest(test/ros/two_trainers.test DEPENDENCIES test_trainer_threads)
  # A finished train.launch ends as a success: exit status 0, no banner, every message in the
  # bag. roslaunch runs on a master of its own, as from a plain shell.
  catkin_add_gtest(test_run_end test/ros/test_run_end.cpp)
  target_link_libraries(test_run_end ppos_nodes)
  add_dependencies(test_run_end ppos_trainer ppos_sim ppos_nodelets)
  ppos_strict_warnings(test_run_end)
  add_rostest_gtest(test_train_parity test/ros/train_parity.test test/ros/test_train_parity.cpp)
  target_link_libraries(test_train_parity ppos_nodes ppos_analysis)
  add_dependencies(test_train_parity ppos_train ppos_trainer ppos_sim)
  ppos_strict_warnings(test_train_parity)
  # One user config file, the same configuration through train.launch and ppos_train.
  add_rostest_gtest(test_config_file_parity test/ros/config_file_parity.test
    test/ros/test_config_file_parity.cpp)
  target_link_libraries(test_config_file_parity ppos_nodes)
  add_dependencies(test_config_file_parity ppos_train ppos_trainer ppos_sim)
  ppos_strict_warnings(test_config_file_parity)
  # ppos_policy's controller mode driving ppos_sim's robot mode over a robot's topics, against
  # the lockstep evaluation of the same checkpoint (trained in the test by ppos_train).
  add_rostest_gtest(test_controller test/ros/controller.test test/ros/test_controller.cpp)
  target_link_libraries(test_controller ppos_nodes)
  add_dependencies(test_controller ppos_train ppos_sim ppos_policy ppos_loopback_bind)
  ppos_strict_warnings(test_controller)
  # sim_node.test's "other node": a process of its own, with a caller id of its own.
  add_executable(rogue_action_publisher test/ros/rogue_action_publisher.cpp)
  target_link_libraries(rogue_action_publisher ppos_nodes)
  ppos_strict_warnings(rogue_action_publisher)
  add_dependencies(test_sim_node rogue_action_publisher)
  target_compile_definitions(test_sim_node PRIVATE
    PPOS_ROGUE_ACTION_PUBLISHER="$<TARGET_FILE:rogue_action_publisher>")
endif()

# ---------------------------------------------------------------------------------------------------
# Install
# ---------------------------------------------------------------------------------------------------
install(TARGETS ppos_core ppos_envs ppos_taskfile ppos_evaluation ppos_training ppos_nodes ppos_nodelets ppos_loopback_bind
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS ppos_sim ppos_trainer ppos_policy ppos_train ppos_train_lqr
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# Public headers: what a user's own code includes (the ROS-free core, tasks, evaluation and
# training run; the node classes for nodelet users and their message conversion) and every header
# they include. The rest (kernels, file helpers, the analysis, rendering, node internals, test
# helpers) stays in the source tree. The message and service headers are generated and installed
# by generate_messages(). test/packaging/check_public_headers.py (a test) checks that no public
# header includes one that is not installed.
set(PPOS_PUBLIC_HEADERS
  core/adam.hpp core/binary_io.hpp core/checkpoint.hpp core/clip.hpp
  core/deterministic_policy.hpp core/episode_rollout_buffer.hpp core/episode_tracker.hpp
  core/gae.hpp core/gaussian_policy.hpp core/mlp.hpp core/online_trainer.hpp core/ppo_agent.hpp
  core/ppo_config.hpp core/ppo_loss.hpp core/reward_scaler.hpp core/rng.hpp
  core/rollout_buffer.hpp core/running_mean_std.hpp core/sample_rollout_buffer.hpp
  core/thread_team.hpp core/types.hpp
  envs/env_pool.hpp envs/random.hpp envs/task.hpp envs/task_options.hpp envs/task_registry.hpp
  envs/thread_affinity.hpp
  evaluation/policy_evaluator.hpp
  training/alpha_setting.hpp training/checkpoint_path.hpp training/env_pool_stream.hpp
  training/log_sink.hpp training/progress_file.hpp training/progress_format.hpp
  training/resume.hpp training/training_run.hpp training/config_file.hpp
  training/train_command_line.hpp
  ros/sim_node.hpp ros/trainer_node.hpp ros/policy_node.hpp ros/message_conversion.hpp
  ros/immediate_callback_queue.hpp ros/sim_health.hpp ros/simulator_link.hpp ros/run_bag.hpp
  ros/run_bag_topics.hpp ros/episode_bag.hpp render/recorded_episode.hpp
  ros/policy_controller.hpp ros/command_watchdog.hpp ros/controller_health.hpp
  ros/robot_state_messages.hpp
  training/episode_recording.hpp training/lockstep_stream.hpp training/stream_driver.hpp
  training/trainer_health.hpp training/trainer_settings.hpp
  envs/described_task.hpp envs/task_description.hpp envs/task_plan.hpp envs/task_quantity.hpp
  envs/observed_joints.hpp envs/measured_observation.hpp
  taskfile/task_file.hpp taskfile/task_file_loader.hpp taskfile/task_search.hpp
)
foreach(header ${PPOS_PUBLIC_HEADERS})
  get_filename_component(header_dir "${header}" DIRECTORY)
  install(FILES include/ppos/${header} DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}/${header_dir})
endforeach()
string(REPLACE ";" "\n" ppos_public_header_lines "${PPOS_PUBLIC_HEADERS}")
file(WRITE "${PROJECT_BINARY_DIR}/public_headers.txt" "${ppos_public_header_lines}\n")
install(DIRECTORY models tasks config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---------------------------------------------------------------------------------------------------
# ppos_render: videos of episodes drawn by MuJoCo offscreen (EGL on Mesa's surfaceless platform,
# no display) and encoded by FFmpeg run as a subprocess. The renderer is ROS-free; only the
# episode bag reader knows rosbag.
# ---------------------------------------------------------------------------------------------------
find_package(OpenGL REQUIRED COMPONENTS EGL)
add_library(ppos_render_core
  src/render/egl_context.cpp
  src/render/offscreen_renderer.cpp
  src/render/video_encoder.cpp
  src/render/episode_video.cpp
  src/render/checkpoint_rollout.cpp
)
target_include_directories(ppos_render_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ppos_render_core PUBLIC ppos_envs ppos_evaluation mujoco::mujoco OpenGL::EGL)
ppos_strict_warnings(ppos_render_core)

# The episode bags it reads are ppos_nodes' (src/ros/episode_bag.cpp).
add_executable(ppos_render src/apps/render_main.cpp)
target_link_libraries(ppos_render ppos_render_core ppos_nodes ppos_taskfile ppos_cli)
ppos_strict_warnings(ppos_render)
install(TARGETS ppos_render_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS ppos_render RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # The markers of every task through real simulators and their tf.
  add_rostest_gtest(test_robot_markers test/ros/robot_markers.test test/ros/test_robot_markers.cpp)
  target_link_libraries(test_robot_markers ppos_nodes)
  ppos_strict_warnings(test_robot_markers)
  # A real RViz under Xvfb (Debian's rviz, xvfb, imagemagick) on rviz/ppos.rviz.
  add_rostest_gtest(test_rviz_view test/ros/rviz_view.test test/ros/test_rviz_view.cpp)
  target_link_libraries(test_rviz_view ${catkin_LIBRARIES})
  target_include_directories(test_rviz_view SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
  target_include_directories(test_rviz_view PRIVATE ${PROJECT_SOURCE_DIR}/include)  # node_pid.hpp
  ppos_strict_warnings(test_rviz_view)
  add_dependencies(test_rviz_view ppos_sim)
  # The same view through watch.launch's rviz/ppos_watch.rviz and its frames (ppos_watch/env0/...).
  add_rostest(test/ros/rviz_watch_view.test DEPENDENCIES test_rviz_view)
  # An episode of a real training rendered offscreen, encoded and probed; bad inputs.
  add_rostest_gtest(test_render_episode test/render/render_episode.test
    test/render/test_render_episode.cpp)
  target_link_libraries(test_render_episode ppos_render_core ppos_nodes)
  ppos_strict_warnings(test_render_episode)
  add_dependencies(test_render_episode ppos_render ppos_sim ppos_trainer)
endif()

# ---------------------------------------------------------------------------------------------------
# ppos_sweep: a grid of ppos_train runs, here K at a time or as a Slurm job array: the Python
# package ppos.sweep (src/ppos/sweep; python3-yaml, python3-tqdm) behind the thin script
# scripts/ppos_sweep. `rosrun ppos ppos_sweep` runs it from devel or install space, and
# `python3 scripts/ppos_sweep` from the source tree. The script is not executable in the source
# tree on purpose: rosrun searches the package directory, which holds the devel space (devel/),
# and an executable source script beside the devel relay makes `rosrun ppos ppos_sweep` ask which
# one to run instead of running it (install(PROGRAMS) makes the installed copy executable).
# ---------------------------------------------------------------------------------------------------
catkin_install_python(PROGRAMS scripts/ppos_sweep DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# rospy examples (docs/interfaces.md): `rosrun ppos get_action_client.py`, `episode_listener.py`.
catkin_install_python(PROGRAMS scripts/examples/get_action_client.py
  scripts/examples/episode_listener.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # pytest (python3-pytest) per suite, each writing its JUnit file (pytest's xunit2, which
  # scripts/count_test_results.py reads case by case; no cache written into the source tree):
  #   unit: grids, names, the cell lock, decisions, signals, corrupt checkpoints, the archive and
  #         the sbatch scripts, with a fake ppos_train (test/sweep/fake_train.py);
  #   local: the real ppos_train and ppos_analyze: a SIGKILLed sweep finished by a rerun, two
  #         sweeps on one directory, SIGTERM then resume, a corrupt checkpoint;
  #   slurm: a private single-node Slurm cluster (root; slurm-wlm, munge): the smoke grid as an
  #         array, a local sweep beside an array, a requeued task.
  set(ppos_sweep_test_deps ppos_analyze)
  if(TARGET ppos_train)
    list(APPEND ppos_sweep_test_deps ppos_train)
  endif()
  foreach(suite unit local slurm)
    catkin_run_tests_target(python sweep_${suite} python-sweep_${suite}.xml
      COMMAND "PPOS_BIN_DIR=${CATKIN_DEVEL_PREFIX}/lib/ppos /usr/bin/python3 -m pytest -p no:cacheprovider -q --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/python-sweep_${suite}.xml ${PROJECT_SOURCE_DIR}/test/sweep/test_sweep_${suite}.py"
      DEPENDENCIES ${ppos_sweep_test_deps})
  endforeach()
  # ppos.checkpoint and ppos.policy (NumPy) against ppos_policy's get_action.
  catkin_run_tests_target(python python_policy python-policy.xml
    COMMAND "PPOS_BIN_DIR=${CATKIN_DEVEL_PREFIX}/lib/ppos /usr/bin/python3 -m pytest -p no:cacheprovider -q --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/python-policy.xml ${PROJECT_SOURCE_DIR}/test/python/test_policy.py"
    DEPENDENCIES ppos_train ppos_policy)
  # scripts/main_job.sh runs its master on a port of its own unless ROS_MASTER_URI is set.
  catkin_run_tests_target(python main_job_port python-main_job_port.xml
    COMMAND "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/sweep/junit_runner.py ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/python-main_job_port.xml ${PROJECT_SOURCE_DIR}/test/scripts/test_main_job.py")
  # scripts/spread_tests.py (the paper's spread claim, make_results.sh): Pitman-Morgan, Holm.
  catkin_run_tests_target(python spread_tests python-spread_tests.xml
    COMMAND "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/sweep/junit_runner.py ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/python-spread_tests.xml ${PROJECT_SOURCE_DIR}/test/scripts/test_spread_tests.py")
  # scripts/seeds_needed.py (make_results.sh): the paired t-test's power against a simulation,
  # Cohen's counts, the std's upper bound, the table from ppos_analyze's files.
  catkin_run_tests_target(python seeds_needed python-seeds_needed.xml
    COMMAND "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/sweep/junit_runner.py ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/python-seeds_needed.xml ${PROJECT_SOURCE_DIR}/test/scripts/test_seeds_needed.py")
  # scripts/grid_costs.py (docs/benchmarks.md): a resumed cell's time over all its attempts.
  catkin_run_tests_target(python grid_costs python-grid_costs.xml
    COMMAND "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/sweep/junit_runner.py ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/python-grid_costs.xml ${PROJECT_SOURCE_DIR}/test/scripts/test_grid_costs.py")
  # The installed headers are self-contained: none includes a header that is not installed.
  catkin_run_tests_target(python public_headers python-public_headers.xml
    COMMAND "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/packaging/check_public_headers.py ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/python-public_headers.xml ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/public_headers.txt")
  # Two network hosts on this machine: network namespaces joined by a veth pair, made by the
  # test (root; iproute2, util-linux's nsenter), train.launch local_sim:=false in one and
  # sim.launch in the other, training through the veth. It fails, saying why, where namespaces
  # cannot be made. A unittest module run by test/sweep/junit_runner.py, which writes its JUnit
  # file.
  catkin_run_tests_target(python network_two_hosts python-network_two_hosts.xml
    COMMAND "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/sweep/junit_runner.py ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/python-network_two_hosts.xml ${PROJECT_SOURCE_DIR}/test/network/test_two_hosts.py"
    DEPENDENCIES ppos_sim ppos_trainer ppos_loopback_bind)
endif()
