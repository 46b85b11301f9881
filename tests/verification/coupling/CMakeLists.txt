find_package(nlohmann_json REQUIRED)
# CFD-DEM coupling verification: packed bed against Ergun, fluidized-bed
# pressure plateau against the bed weight, single-particle terminal velocity
# against an independent Hoelzer-Sommerfeld solve, U_mf by Rhodes' ramp
# against Ergun, momentum exchange
# audit (in the packed-bed runs), fluidized plateau and the whole system's
# momentum balance. The terminal-velocity cases and the packed beds (through
# sqdem::sim::run, as `mpirun sqdem run` does) also run on 2 ranks (gas in
# two slabs, particles replicated, fields gathered by the coupler).
sqdem_add_test(coupling_packed_bed SOURCES test_packed_bed.cpp RANKS 1 2
  LIBRARIES nlohmann_json::nlohmann_json LABELS verification)
sqdem_add_test(coupling_terminal_velocity SOURCES test_terminal_velocity.cpp RANKS 1 2
 LIBRARIES nlohmann_json::nlohmann_json LABELS verification)
sqdem_add_test(coupling_fluidized_plateau SOURCES test_fluidized_plateau.cpp
  LIBRARIES nlohmann_json::nlohmann_json LABELS verification)
sqdem_add_test(coupling_umf_ramp SOURCES test_umf_ramp.cpp LIBRARIES nlohmann_json::nlohmann_json
  LABELS verification)
# The paper's bed, reduced: the shipped decks of cases/paper-bed on a narrow
# periodic slice (2000 ellipsoids; about 4 minutes on one core).
sqdem_add_test(paper_bed_slice SOURCES test_paper_bed_slice.cpp LIBRARIES nlohmann_json::nlohmann_json
  LABELS verification)
target_compile_definitions(test_paper_bed_slice PRIVATE SQDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sqdem_add_test(paper_bed_wide_slice SOURCES test_paper_bed_wide_slice.cpp LIBRARIES nlohmann_json::nlohmann_json
  LABELS verification)
target_compile_definitions(test_paper_bed_wide_slice PRIVATE SQDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# ~10 min on a quiet core (pour and settle of 4000 ellipsoids, 1.2 s of
# bubbling), 32 min with the machine loaded 5x: above scripts/test's default.
set_tests_properties(paper_bed_wide_slice PROPERTIES TIMEOUT 2400)
# Plugins the decks and tests load from the build tree.
set(_coupling_plugins sqdem_drag_holzer_sommerfeld sqdem_drag_gidaspow sqdem_contact_hertz_mindlin
  sqdem_observer_pressure_probes sqdem_observer_umf_ramp sqdem_observer_time_average sqdem_observer_lacey
  sqdem_observer_dispersion sqdem_observer_bed_height)
foreach(t coupling_packed_bed coupling_terminal_velocity coupling_umf_ramp coupling_fluidized_plateau
    paper_bed_slice paper_bed_wide_slice)
  add_dependencies(test_${t} ${_coupling_plugins})
endforeach()
