<?xml version="1.0" encoding="UTF-8"?>
<testsuite tests="1" failures="1" time="1" errors="0" name="gtest-test_parameters.xml">
  <testcase name="test_ran" status="run" time="1" classname="Results">
    <failure message="Unable to find test results for gtest-test_parameters.xml, test did not run.
Expected results in build/test_results/tactile_grasp_controller/gtest-test_parameters.xml" type=""/>
  </testcase>
</testsuite>
