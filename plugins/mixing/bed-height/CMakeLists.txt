sqdem_add_plugin(bed-height CATEGORY observer SOURCES bed_height.cpp)
