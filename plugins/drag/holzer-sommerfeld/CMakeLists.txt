sqdem_add_plugin(holzer-sommerfeld CATEGORY drag SOURCES holzer_sommerfeld.cpp)
