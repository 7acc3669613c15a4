<?xml version="1.0"?>
<package format="2">
  <name>nachi7601</name>
  <version>0.1.0</version>
  <description>A Nachi-7601-like six-axis arm with wrist link shifts, written for PROPS twin.</description>
  <maintainer email="props@example.invalid">PROPS twin</maintainer>
  <license>BSD-3-Clause</license>
</package>
