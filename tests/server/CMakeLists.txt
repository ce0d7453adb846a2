adit_add_test(test_server
  SOURCES run_report_test.cpp
  LIBS adit::server)
