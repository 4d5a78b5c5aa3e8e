# The demo's report (scripts/report/harbour_report.py, python3 + matplotlib) on a real log.
add_test(NAME report_on_a_campaign_log
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE_DIR:harbour>)
set_tests_properties(report_on_a_campaign_log PROPERTIES
  LABELS "integration;report" TIMEOUT 60
  ENVIRONMENT CYCLONEDDS_URI=file://${HARBOUR_TEST_DDS_CONFIG})
