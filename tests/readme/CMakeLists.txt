# Every command block of README.md, run against the real binaries and a real server on a free
# loopback port (run_readme.py), so the README cannot drift from the code.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME readme_commands
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_readme.py
                 --readme ${CMAKE_SOURCE_DIR}/README.md --source-dir ${CMAKE_SOURCE_DIR} --build-dir ${CMAKE_BINARY_DIR})
set_tests_properties(readme_commands PROPERTIES TIMEOUT 2400 PROCESSORS 2)
