<?xml version="1.0" encoding="utf-8"?>
<testsuite errors="1" failures="0" name="unittest.suite.TestSuite" tests="2" time="0.000"><testcase classname="__main__.TeardownDies" name="test_a" time="0.0000" /><testcase classname="__main__.TeardownDies" name="test_b" time="0.0000" /><system-out>&lt;![CDATA[

]]&gt;</system-out><system-err>&lt;![CDATA[

]]&gt;</system-err></testsuite>
