add_executable(bench_contact bench_contact.cpp)
# Shares the pair generator with the verification tests.
target_include_directories(bench_contact PRIVATE ${PROJECT_SOURCE_DIR}/tests/verification/contact)
target_link_libraries(bench_contact PRIVATE sqdem_core sqdem_warnings)
