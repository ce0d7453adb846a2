# deploy/demo.sh, short: the built adit-server, adit-agent and adit CLI on the mine scenario
# (two quadrupeds, two tasks, as fast as the CPUs allow), its working folder under the build.
add_test(NAME deploy_demo_short
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh ${CMAKE_SOURCE_DIR}/deploy/demo.sh
                 ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/tests/demo)
set_tests_properties(deploy_demo_short PROPERTIES TIMEOUT 600 LABELS "demo;process")
