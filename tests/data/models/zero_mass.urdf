<?xml version="1.0"?>
<!-- Every link massless: nothing to lift, and M(r) singular. -->
<robot name="zero_mass">
  <link name="base_link"/>
  <link name="tip"/>
  <joint name="tip_joint" type="fixed">
    <parent link="base_link"/>
    <child link="tip"/>
  </joint>
</robot>
