<?xml version="1.0" encoding="UTF-8"?>
<testsuite name="Driver" tests="1" failures="0" errors="0">
  <testcase classname="Driver" name="reads"/>
  <error message="suite setup failed" type="ModuleNotFoundError">No module named 'u6'</error>
</testsuite>
