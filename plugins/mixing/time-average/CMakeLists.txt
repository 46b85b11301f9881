sqdem_add_plugin(time-average CATEGORY observer SOURCES time_average.cpp)
