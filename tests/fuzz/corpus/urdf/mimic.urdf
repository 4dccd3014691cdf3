<robot name="gripper"><link name="palm"/><link name="left"><collision><geometry><mesh filename="package://g/l.stl"/></geometry></collision></link><link name="right"/>
<joint name="l" type="prismatic"><parent link="palm"/><child link="left"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
<joint name="r" type="prismatic"><parent link="palm"/><child link="right"/><axis xyz="0 1 0"/><limit lower="-0.04" upper="0" effort="1" velocity="1"/><mimic joint="l" multiplier="-1"/></joint></robot>
