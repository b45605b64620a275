# The `maif` command line: one file per subcommand, registered in main.cpp (see commands.hpp).
add_executable(maif
  main.cpp
  babble_command.cpp
  babbling.cpp
  cli_parsing.cpp
  controllers.cpp
  maif_controller.cpp
  plots.cpp
  reach_metrics.cpp
  reach_tasks.cpp
  render_command.cpp
  sim_command.cpp
  sim_loop.cpp
  train_command.cpp
  mvae_eval_command.cpp)
target_link_libraries(maif PRIVATE maif_warnings maif_plant maif_camera maif_kernel maif_nets maif_atomic_file CLI11::CLI11 nlohmann_json::nlohmann_json)

# The MAIF kernel with the shipped model (codegen/) is compiled in one object library with the kernel's
# fast flags; only plain arrays cross into the rest of the app (maif_runtime.hpp), so Eigen's ABI stays
# that of the other libraries. MAIF_DEV_RANDOM_MODEL builds it against the random-init test model, for
# development before a trained model exists.
option(MAIF_DEV_RANDOM_MODEL "Build the maif controller against the random-init test model" OFF)
add_library(maif_runtime OBJECT maif_runtime.cpp)
target_link_libraries(maif_runtime PRIVATE maif_warnings maif_kernel_fast)
if(TARGET maif_model_mvae128 AND NOT MAIF_DEV_RANDOM_MODEL)
  target_link_libraries(maif_runtime PRIVATE maif_model_mvae128)
  target_compile_definitions(maif_runtime PRIVATE MAIF_MODEL_HEADER="maif/model/mvae128.hpp"
                             MAIF_MODEL_TYPE=maif::model::mvae128)
  target_compile_definitions(maif PRIVATE MAIF_DEFAULT_WEIGHTS="${MAIF_DATA_DIR}/weights/mvae128.safetensors")
elseif(MAIF_DEV_RANDOM_MODEL)
  target_link_libraries(maif_runtime PRIVATE maif_model_mvae128_random)
  target_compile_definitions(maif_runtime PRIVATE MAIF_MODEL_HEADER="maif/model/mvae128_random.hpp"
                             MAIF_MODEL_TYPE=maif::model::mvae128_random)
  target_compile_definitions(maif PRIVATE
                             MAIF_DEFAULT_WEIGHTS="${CMAKE_BINARY_DIR}/generated/weights/mvae128_random.safetensors")
else()
  target_compile_definitions(maif PRIVATE MAIF_DEFAULT_WEIGHTS="")
endif()
target_link_libraries(maif PRIVATE maif_runtime)
