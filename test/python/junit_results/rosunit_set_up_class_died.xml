<?xml version="1.0" encoding="utf-8"?>
<testsuite errors="1" failures="0" name="unittest.suite.TestSuite" tests="0" time="0.000"><system-out>&lt;![CDATA[

]]&gt;</system-out><system-err>&lt;![CDATA[

]]&gt;</system-err></testsuite>
