sqdem_add_plugin(linear-spring-dashpot CATEGORY contact SOURCES linear_spring_dashpot.cpp)
