sqdem_add_test(contact_law_collisions SOURCES test_collisions.cpp LABELS contact verification)
target_include_directories(test_contact_law_collisions PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../unit/contact_laws)
# The plugins must exist before the test dlopens them from the build tree.
add_dependencies(test_contact_law_collisions sqdem_contact_linear_spring_dashpot sqdem_contact_hertz_mindlin)
