# server/openapi.json: a valid OpenAPI 3.0 document (swagger-parser), a typed client generated
# from it (openapi-typescript) and the web page's API calls type-checked against it (tsc).
# The tools are pinned in package-lock.json and installed by run.sh with `npm ci`.
add_test(NAME openapi_spec COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh
         --spec ${CMAKE_SOURCE_DIR}/server/openapi.json --web-src ${CMAKE_SOURCE_DIR}/web/src)
set_tests_properties(openapi_spec PROPERTIES TIMEOUT 300 RESOURCE_LOCK openapi_node_modules)
