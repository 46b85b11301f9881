sqdem_add_plugin(hopper-discharge CATEGORY observer SOURCES hopper_discharge.cpp)
