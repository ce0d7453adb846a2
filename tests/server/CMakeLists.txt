adit_add_test(test_server
  SOURCES dispatch_cli_test.cpp run_report_test.cpp schedule_test.cpp
  LIBS adit::server adit::sim)
