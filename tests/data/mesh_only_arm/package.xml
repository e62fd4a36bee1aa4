<?xml version="1.0"?>
<!-- Minimal ROS package manifest so package://mesh_only_arm/... resolves to this directory. -->
<package format="2">
  <name>mesh_only_arm</name>
  <version>0.1.0</version>
  <description>throwmap test robot whose collision and visual geometry are meshes only.</description>
  <maintainer email="throwmap@example.invalid">throwmap</maintainer>
  <license>MIT</license>
</package>
