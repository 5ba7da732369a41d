<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="4" failures="1" disabled="1" errors="0" time="0" timestamp="2026-12-14T18:30:55.636" name="AllTests">
  <testsuite name="Suite" tests="4" failures="1" disabled="1" skipped="1" errors="0" time="0" timestamp="2026-12-14T18:30:55.636">
    <testcase name="Passes" file="t.cpp" line="2" status="run" result="completed" time="0" timestamp="2026-12-14T18:30:55.636" classname="Suite" />
    <testcase name="Fails" file="t.cpp" line="3" status="run" result="completed" time="0" timestamp="2026-12-14T18:30:55.636" classname="Suite">
      <failure message="t.cpp:3&#x0A;Expected equality of these values:&#x0A;  1&#x0A;  2" type=""><![CDATA[t.cpp:3
Expected equality of these values:
  1
  2]]></failure>
      <failure message="t.cpp:3&#x0A;Expected equality of these values:&#x0A;  3&#x0A;  4" type=""><![CDATA[t.cpp:3
Expected equality of these values:
  3
  4]]></failure>
    </testcase>
    <testcase name="DISABLED_Off" file="t.cpp" line="4" status="notrun" result="suppressed" time="0" timestamp="1970-01-01T00:00:00.000" classname="Suite" />
    <testcase name="Skips" file="t.cpp" line="5" status="run" result="skipped" time="0" timestamp="2026-12-14T18:30:55.636" classname="Suite">
      <skipped message="t.cpp:5&#x0A;no"><![CDATA[t.cpp:5
no]]></skipped>
    </testcase>
  </testsuite>
</testsuites>
