sqdem_add_plugin(gidaspow CATEGORY drag SOURCES gidaspow.cpp)
