<?xml version="1.0" encoding="utf-8"?>
<testsuite errors="0" failures="0" name="unittest.suite.TestSuite" tests="1" time="5.230"><testcase classname="rostest.runner.RosTest" name="testlabjack_publisher" time="5.2294" /><system-out>&lt;![CDATA[
[ROSTEST]setup[/work/test/ros/labjack_publisher.test] starting
]]&gt;</system-out><system-err>&lt;![CDATA[
]]&gt;</system-err></testsuite>
