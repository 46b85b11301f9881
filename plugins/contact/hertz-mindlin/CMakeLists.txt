sqdem_add_plugin(hertz-mindlin CATEGORY contact SOURCES hertz_mindlin.cpp)
# sqrt without errno: one instruction, and a norm whose result is unused (no
# rolling friction) can be dropped. Values are unchanged; only errno is never set.
target_compile_options(sqdem_contact_hertz_mindlin PRIVATE -fno-math-errno)
