# The scripts of scripts/, run as a user runs them (against stand-ins for what the build host
# does not have: Slurm's sbatch).
add_test(NAME scripts.slurm_sweep_retries_a_failed_shard_once_and_merges_what_one_run_writes
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:sbnav>)
set_tests_properties(scripts.slurm_sweep_retries_a_failed_shard_once_and_merges_what_one_run_writes PROPERTIES
  LABELS cli TIMEOUT 300)
