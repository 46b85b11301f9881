sqdem_add_test(contact_laws SOURCES test_contact_laws.cpp LABELS contact unit)
# The plugins must exist before the test dlopens them from the build tree.
add_dependencies(test_contact_laws sqdem_contact_linear_spring_dashpot sqdem_contact_hertz_mindlin)
