# libFuzzer targets (MNDQ_FUZZ=ON, clang; deploy/test.sh --only=fuzz), one per parser of what
# comes from outside: map files, the payloads of every topic, checkpoint files. Seed corpora
# in corpus/<target>/: the maps of deploy/maps and a few edge cases; fuzz_make_seeds writes
# the wire and checkpoint ones.
function(mndq_fuzz_target NAME)
  add_executable(${NAME} ${NAME}.cc)
  target_compile_options(${NAME} PRIVATE ${MNDQ_WARNINGS} -fsanitize=fuzzer)
  target_link_options(${NAME} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${NAME} PRIVATE MNDQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${NAME} PRIVATE ${ARGN})
endfunction()

mndq_fuzz_target(map_fuzzer mndq_env glog::glog)
mndq_fuzz_target(wire_fuzzer mndq_learner_lib mndq_wire glog::glog)
mndq_fuzz_target(checkpoint_fuzzer mndq_learner_lib glog::glog)

add_executable(fuzz_make_seeds make_seeds.cc)
target_compile_options(fuzz_make_seeds PRIVATE ${MNDQ_WARNINGS})
target_compile_definitions(fuzz_make_seeds PRIVATE MNDQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fuzz_make_seeds PRIVATE mndq_learner_lib mndq_actor_lib)
