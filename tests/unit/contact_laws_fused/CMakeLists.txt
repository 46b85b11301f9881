sqdem_add_test(contact_laws_fused SOURCES test_fused_contact.cpp LABELS contact unit)
# The plugins must exist before the test dlopens them from the build tree.
add_dependencies(test_contact_laws_fused sqdem_contact_linear_spring_dashpot sqdem_contact_hertz_mindlin)
