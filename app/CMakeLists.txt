# app/: the closed loop as a library (maif_app: the loop, the controller adapters, tasks, metrics,
# reports, babbling) and the thin `maif` command line over it (main.cpp and one file per subcommand,
# registered in main.cpp, see commands.hpp). Tests link maif_app, or a part of it where that is all
# they test, which keeps the sanitizer trees small: maif_app_reports (reach metrics and figures, no
# controller) and maif_loop (the closed loop with the baseline controllers and babbling, no MAIF model).
add_library(maif_app_reports STATIC plots.cpp reach_metrics.cpp)
target_include_directories(maif_app_reports PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(maif_app_reports PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json maif_atomic_file PRIVATE maif_warnings)

add_library(maif_loop STATIC
  babbling.cpp
  baseline_controllers.cpp
  closed_loop.cpp
  loop_faults.cpp
  reach_tasks.cpp)
maif_unity_build(maif_loop 8)  # one batch
target_include_directories(maif_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(maif_loop
  PUBLIC maif_plant maif_camera maif_kernel maif_nets Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE maif_warnings)

add_library(maif_app STATIC
  soak_monitor.cpp
  controllers.cpp
  loop_observers.cpp
  maif_controller.cpp
  report_jobs.cpp
  report_plan.cpp
  report_render.cpp
  report_runner.cpp
  report_store.cpp
  sim_loop.cpp)
maif_unity_build(maif_app 5)  # two batches
target_include_directories(maif_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(maif_app
  PUBLIC maif_loop maif_app_reports maif_plant maif_camera maif_kernel maif_nets Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE maif_warnings)

# The MAIF kernel with the shipped model (codegen/) is compiled in one object library with the kernel's
# fast flags; only plain arrays cross into the rest of the app (maif_runtime.hpp), so Eigen's ABI stays
# that of the other libraries. The model's weights come from its one object file (maif_model_mvae128):
# nothing is read from data/weights/ at run time. MAIF_DEV_RANDOM_MODEL builds it against the
# random-init test model, for development before a trained model exists.
option(MAIF_DEV_RANDOM_MODEL "Build the maif controller against the random-init test model" OFF)
add_library(maif_runtime OBJECT maif_runtime.cpp)
target_link_libraries(maif_runtime PRIVATE maif_warnings maif_kernel_fast)
if(TARGET maif_model_mvae128 AND NOT MAIF_DEV_RANDOM_MODEL)
  target_link_libraries(maif_runtime PRIVATE maif_model_mvae128)
  target_compile_definitions(maif_runtime PRIVATE MAIF_MODEL_HEADER="maif/model/mvae128.hpp"
                             MAIF_MODEL_TYPE=maif::model::mvae128 MAIF_MODEL_Q8_TYPE=maif::model::mvae128_q8)
elseif(MAIF_DEV_RANDOM_MODEL)
  target_link_libraries(maif_runtime PRIVATE maif_model_mvae128_random)
  target_compile_definitions(maif_runtime PRIVATE MAIF_MODEL_HEADER="maif/model/mvae128_random.hpp"
                             MAIF_MODEL_TYPE=maif::model::mvae128_random)
endif()
target_link_libraries(maif_app PRIVATE maif_runtime)

add_executable(maif
  main.cpp
  babble_command.cpp
  cli_parsing.cpp
  render_command.cpp
  report_command.cpp
  sim_command.cpp
  train_command.cpp
  mvae_eval_command.cpp
  dataset_stats_command.cpp
  golden_command.cpp)
maif_unity_build(maif 5)  # two batches: CLI11 compiled twice instead of ten times
target_link_libraries(maif PRIVATE maif_warnings maif_app CLI11::CLI11 maif_golden_tool maif_c_fixture32)
if(TARGET maif_c_mvae128)
  target_link_libraries(maif PRIVATE maif_c_mvae128)
  target_compile_definitions(maif PRIVATE MAIF_APP_HAS_MVAE128)
endif()
