sqdem_add_test(drag_laws SOURCES test_drag_laws.cpp)
# The plugins must exist before the test dlopens them from the build tree.
add_dependencies(test_drag_laws sqdem_drag_holzer_sommerfeld sqdem_drag_ganser sqdem_drag_di_felice
  sqdem_drag_gidaspow)
