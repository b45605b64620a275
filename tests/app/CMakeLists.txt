# tests of the app library (app/) and of the `maif` command line.
# The loop's reach metrics and figures (maif_app_reports): fast, also under the sanitizers.
maif_add_doctest(NAME app_report_tests SOURCES test_reach_metrics.cpp test_plots.cpp LIBS maif_app_reports
                 LABELS sanitize)

# Babbling with the baseline controllers (maif_loop, no MAIF model): also in the ThreadSanitizer tree.
maif_add_doctest(NAME app_babbling_test SOURCES test_babbling.cpp LIBS maif_loop)
if(MAIF_TSAN)
  add_dependencies(maif_tsan_suites app_babbling_test)
  add_test(NAME app_babbling_tsan COMMAND app_babbling_test)
  set_tests_properties(app_babbling_tsan PROPERTIES LABELS tsan
    ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1 suppressions=${PROJECT_SOURCE_DIR}/tests/tsan.supp")
endif()

maif_add_doctest(NAME test_cli SOURCES test_cli_errors.cpp test_sim_command.cpp test_train_resume.cpp PER_CASE)
maif_add_doctest(NAME test_reaching SOURCES test_reaching.cpp PER_CASE)
maif_add_doctest(NAME test_loop_faults SOURCES test_loop_faults.cpp test_soak.cpp PER_CASE)
add_dependencies(test_loop_faults maif)
target_compile_definitions(test_loop_faults PRIVATE MAIF_EXE="$<TARGET_FILE:maif>")
add_dependencies(test_reaching maif)
target_compile_definitions(test_reaching PRIVATE MAIF_EXE="$<TARGET_FILE:maif>")
add_dependencies(test_cli maif)
target_compile_definitions(test_cli PRIVATE MAIF_EXE="$<TARGET_FILE:maif>")
target_link_libraries(test_cli PRIVATE maif_nets)
if(TARGET maif_model_mvae128 AND NOT MAIF_DEV_RANDOM_MODEL)  # the file the compiled-in model came from
  target_compile_definitions(test_cli PRIVATE MAIF_MODEL_WEIGHTS_FILE="${MAIF_MODEL_WEIGHTS}")
endif()
if(TARGET maif_model_mvae128)
  maif_add_doctest(NAME test_maif_reaching SOURCES test_maif_reaching.cpp test_maif_vision.cpp LABELS "slow" PER_CASE)
  add_dependencies(test_maif_reaching maif)
  target_compile_definitions(test_maif_reaching PRIVATE MAIF_EXE="$<TARGET_FILE:maif>")
endif()

# `maif report`: the plan, shards, fingerprints and claims on made-up results (fast), the command end
# to end (--quick, shards + merge byte for byte, --resume after a kill, bad input, the HTML in headless
# Chromium) and the Slurm job array: label "report".
maif_add_doctest(NAME test_report_plan SOURCES test_report_plan.cpp LIBS maif_app)
if(TARGET maif_model_mvae128)
  maif_add_doctest(NAME test_report_command SOURCES test_report_command.cpp LIBS PNG::PNG LABELS "report")
  add_dependencies(test_report_command maif)
  target_compile_definitions(test_report_command PRIVATE MAIF_EXE="$<TARGET_FILE:maif>")
  set_tests_properties(test_report_command PROPERTIES TIMEOUT 3600)  # ~2 min of CPU; 20 min wall at load 10
  # The Slurm job array against a real single-node Slurm the script starts and stops (Debian's slurmctld,
  # slurmd, munge; .ci/setup installs them).
  add_test(NAME test_report_slurm
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_report_slurm.sh $<TARGET_FILE:maif> ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_report_slurm PROPERTIES LABELS "report;slurm" TIMEOUT 900)
endif()
