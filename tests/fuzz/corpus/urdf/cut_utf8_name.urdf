<?xml version="1nk name="arm_link_1"/>
  <link name="arm_link_2"/>
  <link name="arm_link_3"/>
  <link name="arm_link_4"/>
  <link name="arm_link_5"/>
  <link name="arm_link_6"/>
  <link name="arq_link_7"/>
  <link name="ft_sensor_link"/>
  <link name="palm_link"/>
  <link name="camera_link"/>
  <link name="fi<ÿBÿÿß¸ÿþÿÿnger_1_Ì