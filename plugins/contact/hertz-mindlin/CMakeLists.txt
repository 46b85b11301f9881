sqdem_add_plugin(hertz-mindlin CATEGORY contact SOURCES hertz_mindlin.cpp)
