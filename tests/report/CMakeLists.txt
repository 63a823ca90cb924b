# The report's measures (synthetic data), its child-process runner, the quick stability suite
# against the real solver, and the quick sweep with its thresholds (sph-report --quick --check).
add_executable(report_measures_tests measures_test.cpp child_process_test.cpp thresholds_test.cpp)
target_link_libraries(report_measures_tests PRIVATE sph_report GTest::gtest_main)
gtest_discover_tests(report_measures_tests DISCOVERY_TIMEOUT 30)

add_executable(report_stability_tests stability_test.cpp droplet_sigma_test.cpp dam_break_start_test.cpp)
target_link_libraries(report_stability_tests PRIVATE sph_report GTest::gtest_main)
gtest_discover_tests(report_stability_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)

add_test(NAME report_quick_sweep
         COMMAND sph-report --quick --check --out ${CMAKE_CURRENT_BINARY_DIR}/quick)
# 45-97 s wall, 36-66 CPU seconds over three runs at a load average of 4.5-6 (README, "What holds
# these figures"); the generous limit is for a machine loaded by other jobs.
set_tests_properties(report_quick_sweep PROPERTIES TIMEOUT 900)

# A slip outside [0, 1] is refused with the option named, before any case runs.
add_test(NAME report_refuses_a_bad_wall_slip
         COMMAND sph-report --wall-slip 2 --out ${CMAKE_CURRENT_BINARY_DIR}/bad_slip)
set_tests_properties(report_refuses_a_bad_wall_slip PROPERTIES
                     PASS_REGULAR_EXPRESSION "--wall-slip: Value 2 not in range")

# A surface tension out of range is refused with the option named (the droplet's frequency
# against sigma: droplet_sigma_test.cpp).
add_test(NAME report_refuses_a_bad_droplet_sigma
         COMMAND sph-report --droplet-sigma 0 --out ${CMAKE_CURRENT_BINARY_DIR}/bad_sigma)
set_tests_properties(report_refuses_a_bad_droplet_sigma PROPERTIES
                     PASS_REGULAR_EXPRESSION "--droplet-sigma: Value 0 not in range")

# --floating-particles runs the floating box at the counts given (here one, under DFSPH: about
# 1 s) instead of the plan's 5000, and a count of 0 is refused with the option named.
add_test(NAME report_floating_box_at_a_given_count
         COMMAND sph-report --parts validation --cases floating_box --solvers dfsph
                 --floating-particles 1000 --out ${CMAKE_CURRENT_BINARY_DIR}/floating_count)
# The run is announced with the count asked for, and its last progress line (the case's 1.8 s,
# with the count seeded) comes only from a run that went to its end.
set_tests_properties(report_floating_box_at_a_given_count PROPERTIES
                     PASS_REGULAR_EXPRESSION
                     "floating box, dfsph, 1000 particles, adaptive.*floating box dfsph [0-9]+: t = 1.8 s"
                     TIMEOUT 300)
# The fixed bodies under water (--cases submerged) at 5000 particles under DFSPH (about 12 s):
# --check holds each shape's force to the issue's 5% of the displaced water's weight and no
# fluid inside it (tools/report/thresholds.cpp).
add_test(NAME report_submerged_bodies_feel_archimedes_force
         COMMAND sph-report --parts validation --cases submerged --solvers dfsph
                 --submerged-particles 5000 --check
                 --out ${CMAKE_CURRENT_BINARY_DIR}/submerged)
set_tests_properties(report_submerged_bodies_feel_archimedes_force PROPERTIES TIMEOUT 300)
add_test(NAME report_refuses_a_submerged_count_of_zero
         COMMAND sph-report --submerged-particles 0 --out ${CMAKE_CURRENT_BINARY_DIR}/bad_submerged)
set_tests_properties(report_refuses_a_submerged_count_of_zero PROPERTIES
                     PASS_REGULAR_EXPRESSION "--submerged-particles: Value 0 not in range")
add_test(NAME report_refuses_a_floating_count_of_zero
         COMMAND sph-report --floating-particles 0 --out ${CMAKE_CURRENT_BINARY_DIR}/bad_floating)
set_tests_properties(report_refuses_a_floating_count_of_zero PROPERTIES
                     PASS_REGULAR_EXPRESSION "--floating-particles: Value 0 not in range")
