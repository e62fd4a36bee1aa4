<?xml version="1.0"?>
<package format="2">
  <name>vendor_humanoid</name>
  <version>1.0.0</version>
  <description>Test humanoid for throwmap (issue 13)</description>
  <maintainer email="none@example.com">throwmap</maintainer>
  <license>MIT</license>
</package>
