<?xml version="1.0" encoding="utf-8"?>
<testsuite errors="0" failures="1" name="unittest.suite.TestSuite" tests="1" time="0.208"><testcase classname="rostest.runner.RosTest" name="testdying" time="0.2075"><failure type="AssertionError">False is not true : test [dying] did not generate test results
  File "/usr/lib/python3/dist-packages/rostest/runner.py", line 164, in fn
</failure></testcase><system-out>&lt;![CDATA[
]]&gt;</system-out><system-err>&lt;![CDATA[
[dying-1] process has died [pid 31082, exit code 1]
]]&gt;</system-err></testsuite>
