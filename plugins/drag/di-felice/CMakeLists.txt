sqdem_add_plugin(di-felice CATEGORY drag SOURCES di_felice.cpp)
