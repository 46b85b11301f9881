# Deck fuzzer (issue 20): 300 mutated decks through `sqdem check`, 12
# through a few-step `sqdem run`, seeded; about 2-3 minutes on a loaded
# 2-core machine (a check costs ~0.5 s, mostly MPI and plugin start-up). A
# longer soak with other seeds and counts: bench/fuzz/soak.sh.
add_test(NAME deck_fuzz COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/deck_fuzz.py" $<TARGET_FILE:sqdem>
  "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/work" --seed 20 --checks 300)
set_tests_properties(deck_fuzz PROPERTIES LABELS "cli;fuzz" TIMEOUT 600)
