sqdem_add_plugin(ganser CATEGORY drag SOURCES ganser.cpp)
