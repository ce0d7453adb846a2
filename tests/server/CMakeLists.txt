adit_add_test(test_server
  SOURCES dispatch_cli_test.cpp event_log_test.cpp run_report_test.cpp server_config_test.cpp
  LIBS adit::server adit::dispatch_tool adit::sim)
