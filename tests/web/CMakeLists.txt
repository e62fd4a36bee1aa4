# Front-end tests (web/): unit tests of the page's own logic under node's test runner, and
# an end-to-end run in Debian's chromium (playwright-core) against the real throwmap-server.
# web_build (a fixture) builds the page into the build tree with scripts/build-web.sh, so
# the e2e test always sees the current sources. Screenshots: test-artifacts/web/.
find_program(THROWMAP_NODE node)
find_program(THROWMAP_CHROMIUM NAMES chromium chromium-browser)
set(THROWMAP_WEB_DIR ${CMAKE_SOURCE_DIR}/web)
set(THROWMAP_WEB_DIST ${CMAKE_BINARY_DIR}/web-dist)
set(THROWMAP_WEB_ARTIFACTS ${CMAKE_BINARY_DIR}/test-artifacts/web)

if(NOT THROWMAP_NODE OR NOT THROWMAP_CHROMIUM)
  # Fail loudly rather than skip: scripts/install-deps.sh installs both.
  add_test(NAME web_prerequisites
           COMMAND ${CMAKE_COMMAND} -E echo "web tests need node (found: '${THROWMAP_NODE}') and chromium (found: '${THROWMAP_CHROMIUM}'): run scripts/install-deps.sh")
  set_tests_properties(web_prerequisites PROPERTIES WILL_FAIL TRUE)
  return()
endif()

file(GLOB THROWMAP_WEB_UNIT_TESTS CONFIGURE_DEPENDS ${THROWMAP_WEB_DIR}/test/unit/*.test.js)
add_test(NAME web_unit COMMAND ${THROWMAP_NODE} --test ${THROWMAP_WEB_UNIT_TESTS}
         WORKING_DIRECTORY ${THROWMAP_WEB_DIR})
set_tests_properties(web_unit PROPERTIES TIMEOUT 120)

add_test(NAME web_build COMMAND ${CMAKE_SOURCE_DIR}/scripts/build-web.sh ${THROWMAP_WEB_DIST})
set_tests_properties(web_build PROPERTIES TIMEOUT 600 FIXTURES_SETUP web_dist RESOURCE_LOCK web_node_modules)

add_test(NAME web_e2e
         COMMAND ${THROWMAP_NODE} ${THROWMAP_WEB_DIR}/test/e2e/run.mjs
                 --server $<TARGET_FILE:throwmap-server>
                 --static ${THROWMAP_WEB_DIST}
                 --artifacts ${THROWMAP_WEB_ARTIFACTS}
                 --chromium ${THROWMAP_CHROMIUM}
                 --total-ms 420000
         WORKING_DIRECTORY ${THROWMAP_WEB_DIR})
set_tests_properties(web_e2e PROPERTIES TIMEOUT 450 FIXTURES_REQUIRED web_dist PROCESSORS 2)
