# tests/slurm: a resumed 2-rank campaign under a one-node Slurm cluster (resume.sh); it skips with
# exit 77 where Slurm or munge is missing or cannot be started (not root, no cluster).
if(TARGET symdock-mpi)
  add_test(NAME slurm_resume
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh $<TARGET_FILE:symdock> $<TARGET_FILE:symdock-mpi>
                   ${PROJECT_SOURCE_DIR}/problems/matunaga_four_link.yaml)
  set_tests_properties(slurm_resume PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
endif()
