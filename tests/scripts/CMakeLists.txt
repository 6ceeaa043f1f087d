# The scripts of scripts/, run as a user runs them (against stand-ins for what the build host
# does not have: Slurm's sbatch).
add_test(NAME scripts.slurm_sweep_retries_a_failed_shard_once_and_merges_what_one_run_writes
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:sbnav>)
set_tests_properties(scripts.slurm_sweep_retries_a_failed_shard_once_and_merges_what_one_run_writes PROPERTIES
  LABELS cli TIMEOUT 300)

# The same against a real single-node Slurm (Debian's slurm-wlm and munge, daemons started on
# localhost by the test, root only): the merged study equals the unsharded run, and a task
# cancelled with scancel is resubmitted once by the merge job.
add_test(NAME slurm.single_node_cluster_runs_a_sharded_study_and_resubmits_a_cancelled_task
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster_check.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:sbnav>)
set_tests_properties(slurm.single_node_cluster_runs_a_sharded_study_and_resubmits_a_cancelled_task PROPERTIES
  LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 600)
