adit_add_test(test_agent
  SOURCES tracking_controller_test.cpp
  LIBS adit::agent)
