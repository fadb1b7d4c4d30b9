pomnet_test(NAME test_metrics
  SOURCES hungarian_test.cpp metrics_test.cpp csv_test.cpp report_test.cpp tracking_test.cpp
  DEPS pomnet::metrics)
