sqdem_add_plugin(linear-spring-dashpot CATEGORY contact SOURCES linear_spring_dashpot.cpp)
# sqrt without errno: one instruction (values unchanged; errno is never set).
target_compile_options(sqdem_contact_linear_spring_dashpot PRIVATE -fno-math-errno)
