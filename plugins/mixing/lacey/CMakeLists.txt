sqdem_add_plugin(lacey CATEGORY observer SOURCES lacey_observer.cpp)
