add_subdirectory(sqdem)
